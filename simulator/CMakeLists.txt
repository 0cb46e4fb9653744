# The Simbody simulator library and process (issue 3/4).

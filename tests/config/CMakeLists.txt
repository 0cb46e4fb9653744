# Robot config files (docs/stand-config.md): parsing, errors naming the key, RobotSetup.
stance_add_test(stand_config_test SOURCES stand_config_test.cpp LIBS stance_config)
target_compile_definitions(stand_config_test PRIVATE STANCE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

<?xml version="1.0" encoding="UTF-8" ?>
<!--
  stance QoS with failover: stance_profiles.xml (the default; read its notes
  first) with SHARED ownership on the control topics, so that every reader
  gets the output of every instance of the stage upstream (a primary and its
  hot standby, strength 10 and 5), and the stage's own rule picks one
  (bus::OwnerArbiter, docs/topics.md "Failover"): the owner's samples are
  taken; a standby's sample of a tick the owner has not sent within 3 ms
  (the nodes' takeover-ms) is taken instead, and the standby owns the input
  from then on. No Deadline and no liveliness lease: with exclusive ownership
  a 3.5 ms deadline released the owner whenever the whole chain was late for
  a tick (a busy machine) and gave the topic to whichever instance answered
  first, 3205 times in a 6 s run without a kill (docs/benchmarks.md,
  "Ownership"). The timers cost about 60 us a hop besides. The readers keep
  8 samples (KEEP_LAST), not 2: the history holds both instances' samples,
  and with 2 a reader late by a tick lost the owner's.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <!-- No intra-process delivery: a stage with a standby watches its own output
       topic (Republisher::WatchOwner, option republish-on-release) with a reader in
       its own process. Delivered intra-process, a write runs that reader's
       receive path on the writing thread, under the writer's lock, and with
       MANUAL_BY_TOPIC liveliness that path (WLP::sub_liveliness_changed) locks
       the participant's other readers: a stage writing from inside its input
       reader's callback holds those in the other order. Fast DDS 2.9
       deadlocked so in 3 of 12 kill runs (gdb: the main thread's re-send held
       the writer and waited for the input reader; the input callback held the
       reader and waited for the writer). Over the transport the reader's path
       runs on a receive thread that holds no writer. -->
  <library_settings>
    <intraprocess_delivery>OFF</intraprocess_delivery>
  </library_settings>
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>stance_shm</transport_id>
        <type>SHM</type>
        <segment_size>2097152</segment_size>
        <!-- A killed process leaves its ports behind; Fast DDS checks a port's
             health when it opens it and blocked every writer of the process
             for about 330 ms doing so (the default timeout), 3-4 s after a
             kill. 50 ms here: in 8 s lockstep runs killing Phase II or
             actuation, 3 of 8 runs had 8-10 safe ticks with the default,
             0 of 8 with 50 ms (10 ms: also 0, but up to 341 flaps a run). -->
        <healthy_check_timeout_ms>50</healthy_check_timeout_ms>
      </transport_descriptor>
      <transport_descriptor>
        <transport_id>stance_udp</transport_id>
        <type>UDPv4</type>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="shm">
      <rtps>
        <builtin>
          <discovery_config>
            <!-- 250 ms instead of 3 s: see "Participant discovery" in
                 stance_profiles.xml's notes. -->
            <leaseAnnouncement><sec>0</sec><nanosec>250000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
        <userTransports><transport_id>stance_shm</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>

    <participant profile_name="udp">
      <rtps>
        <builtin>
          <discovery_config>
            <!-- 250 ms instead of 3 s: see "Participant discovery" in
                 stance_profiles.xml's notes. -->
            <leaseAnnouncement><sec>0</sec><nanosec>250000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
        <userTransports><transport_id>stance_udp</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>

    <data_writer profile_name="robot_state_writer">
      <qos>
        <reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>1000000</nanosec></max_blocking_time></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <ownership><kind>SHARED</kind></ownership>
        <ownershipStrength><value>10</value></ownershipStrength>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>2</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="robot_state_reader">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <ownership><kind>SHARED</kind></ownership>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="contact_problem_writer">
      <qos>
        <reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>1000000</nanosec></max_blocking_time></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <ownership><kind>SHARED</kind></ownership>
        <ownershipStrength><value>10</value></ownershipStrength>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>2</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="contact_problem_reader">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <ownership><kind>SHARED</kind></ownership>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="contact_solution_writer">
      <qos>
        <reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>1000000</nanosec></max_blocking_time></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <ownership><kind>SHARED</kind></ownership>
        <ownershipStrength><value>10</value></ownershipStrength>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>2</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="contact_solution_reader">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <ownership><kind>SHARED</kind></ownership>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="joint_command_writer">
      <qos>
        <reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>1000000</nanosec></max_blocking_time></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <ownership><kind>SHARED</kind></ownership>
        <ownershipStrength><value>10</value></ownershipStrength>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>2</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="joint_command_reader">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <ownership><kind>SHARED</kind></ownership>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="stage_report_writer">
      <qos>
        <reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>1000000</nanosec></max_blocking_time></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="stage_report_reader">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_reader>
    <!-- motion_command: a driver's velocity command (stance-drive) to the
         estimator, about 20 Hz, not tied to a tick. KEEP_LAST 1: only the
         newest command matters. TRANSIENT_LOCAL: an estimator that joins (or
         is swapped in) while a driver runs gets the driver's last command at
         once instead of at its next send. SHARED ownership: every driver's
         commands get through (the newest wins); no deadline or liveliness:
         the estimator times a silent driver out itself (its command-timeout option). -->
    <data_writer profile_name="motion_command_writer">
      <qos>
        <reliability><kind>RELIABLE</kind><max_blocking_time><sec>0</sec><nanosec>1000000</nanosec></max_blocking_time></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="motion_command_reader">
      <qos>
        <reliability><kind>RELIABLE</kind></reliability>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_reader>
  </profiles>
</dds>

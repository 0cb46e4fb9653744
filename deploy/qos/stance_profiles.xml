<?xml version="1.0" encoding="UTF-8" ?>
<!--
  stance QoS, the default: every DDS setting of the component set lives here, not
  in code (docs/topics.md explains each choice). Nodes load this file by default;
  another file can be given with a node's "qos" option or
  FASTRTPS_DEFAULT_PROFILES_FILE. stance_failover.xml is the same plus Deadline and
  liveliness, for sets with standby instances.

  Participant profiles (a node's "transport" option picks one):
    shm  shared memory only: every stage on one host (also the tests: nothing
         leaves the machine).
    udp  UDPv4 only: stages on different hosts or network namespaces.

  Control topics (robot_state, contact_problem, contact_solution, joint_command):
    BEST_EFFORT, KEEP_LAST 2: the newest tick matters, and a stage detects a
      stale or missing tick by its number (TickHeader.tick) rather than by
      queueing. A reliable sample was three messages (DATA, HEARTBEAT,
      ACKNACK; docs/security.md) and woke the writer's process again for the
      ACKNACK: one hop cost 30-49 us reliable against 14 us best effort here
      (stance-bus-bench, medians), and the composed set's state -> command
      median went from 189-195 to 110-123 us (docs/topics.md, "Reliability").
      A retransmission would come a heartbeat later, ticks too late to be
      used; a lost sample costs its tick either way, and is counted (the
      sim's missed ticks, the stages' stale inputs). stance_failover.xml
      stays RELIABLE for now: its arbiter's takeover was measured reliable,
      not yet best effort.
    EXCLUSIVE ownership: the strongest alive writer owns a topic, so a
      hot-swapped instance with a higher "strength" option takes over (issue 5).
    No Deadline, no liveliness: their timers cost about 60 us per hop on a
      2-core machine (stance-bus-bench, docs/benchmarks.md); the stages check
      the age of their inputs themselves (actuation's deadline, the sim's
      command timeout). A killed owner is then replaced only after the 20 s
      participant lease: use stance_failover.xml when a standby must cover it.
    Data sharing OFF: the shared-memory transport alone is faster here
      (fewer threads to wake per sample).
    SYNCHRONOUS publish: the write happens on the stage's own thread, with no
      extra hop through an asynchronous sender thread.
  stage_report: 1 Hz diagnostics, shared ownership.
  motion_command: a driver's velocity command, KEEP_LAST 1, TRANSIENT_LOCAL (below).

  Participant discovery: every participant announces itself every 250 ms
  (leaseAnnouncement; Fast DDS's default is 3 s). A participant that joins a
  running set (a hot-swapped stage, a standby, stance-spy) can miss the
  answers to its first announcement: Fast DDS 2.9 sends that announcement
  before it registers its own receivers (RTPSParticipantImpl::enable), the
  others answer within a millisecond, only once, and the answers are dropped.
  The newcomer then learns of them at their next periodic announcement. With
  3 s, a stance-spy joining a lockstep set got its first command after
  2.4-3.0 s in 15 of 20 joins over UDP and 4 of 25 over shared memory; with
  250 ms, within 0.35 s in every join (docs/topics.md, "Discovery"). The
  price, 4 announcements a second per participant, did not show in the CPU
  time or latency of 10 s realtime runs. The 20 s lease is unchanged.
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <transport_descriptor>
        <transport_id>stance_shm</transport_id>
        <type>SHM</type>
        <segment_size>2097152</segment_size>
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
            <!-- 250 ms instead of 3 s: "Participant discovery" above. -->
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
            <!-- 250 ms instead of 3 s: "Participant discovery" above. -->
            <leaseAnnouncement><sec>0</sec><nanosec>250000000</nanosec></leaseAnnouncement>
          </discovery_config>
        </builtin>
        <userTransports><transport_id>stance_udp</transport_id></userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
      </rtps>
    </participant>

    <data_writer profile_name="robot_state_writer">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <ownership><kind>EXCLUSIVE</kind></ownership>
        <ownershipStrength><value>10</value></ownershipStrength>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>2</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="robot_state_reader">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <ownership><kind>EXCLUSIVE</kind></ownership>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>2</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="contact_problem_writer">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <ownership><kind>EXCLUSIVE</kind></ownership>
        <ownershipStrength><value>10</value></ownershipStrength>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>2</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="contact_problem_reader">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <ownership><kind>EXCLUSIVE</kind></ownership>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>2</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="contact_solution_writer">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <ownership><kind>EXCLUSIVE</kind></ownership>
        <ownershipStrength><value>10</value></ownershipStrength>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>2</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="contact_solution_reader">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <ownership><kind>EXCLUSIVE</kind></ownership>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>2</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_reader>
    <data_writer profile_name="joint_command_writer">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <ownership><kind>EXCLUSIVE</kind></ownership>
        <ownershipStrength><value>10</value></ownershipStrength>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>2</depth></historyQos></topic>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_writer>
    <data_reader profile_name="joint_command_reader">
      <qos>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <durability><kind>VOLATILE</kind></durability>
        <ownership><kind>EXCLUSIVE</kind></ownership>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <topic><historyQos><kind>KEEP_LAST</kind><depth>2</depth></historyQos></topic>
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

<?xml version="1.0" encoding="UTF-8" ?>
<!--
  exo QoS profiles (Fast DDS 2.9 XML), loaded by every process through dds_transport's
  DdsParticipant before any default QoS is taken. Why each choice: docs/dds.md.
  Profile names are mirrored in components/dds_transport/topics.h (exo::dds::profile).
  Deadlines depend on the sample rate, so they are set in code (EndpointOptions::deadline_ns).
-->
<dds xmlns="http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles">
  <profiles>
    <transport_descriptors>
      <!-- Every message that is not data-sharing (discovery, heartbeats, statuses, other hosts)
           goes over UDPv4. No SHM transport: Fast DDS 2.9's SHM transport locks a peer's port
           mutex from its own threads, and a peer killed while holding it made this process
           abort (docs/dds.md, "Transports"). The control path is data-sharing (below). -->
      <transport_descriptor>
        <transport_id>exo_udp</transport_id>
        <type>UDPv4</type>
        <!-- Within a 1500-byte MTU (1472 bytes of UDP payload): Fast DDS fragments a larger
             sample (the 64 KB sample log) itself, so no datagram is IP-fragmented and a lost
             frame costs one fragment's repair, not a 64 KB datagram's (docs/launch.md, "Network"). -->
        <maxMessageSize>1400</maxMessageSize>
      </transport_descriptor>
    </transport_descriptors>

    <participant profile_name="exo_participant" is_default_profile="true">
      <rtps>
        <userTransports>
          <transport_id>exo_udp</transport_id>
        </userTransports>
        <useBuiltinTransports>false</useBuiltinTransports>
        <builtin>
          <discovery_config>
            <!-- A killed peer is dropped (its readers unmatched) within ~4 s instead of 20 s. -->
            <leaseDuration><sec>4</sec></leaseDuration>
            <leaseAnnouncement><sec>1</sec></leaseAnnouncement>
          </discovery_config>
        </builtin>
      </rtps>
    </participant>

    <!-- ================= realtime control path: measurement, estimate, command ================= -->
    <!-- Best effort, newest sample only, no history for late joiners, written from the caller's
         thread; data-sharing when both ends are on one host. -->
    <data_writer profile_name="control_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>1</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
          <allocated_samples>1</allocated_samples>
          <!-- Data-sharing pool = max_samples + extra_samples: a reader may still hold a few. -->
          <extra_samples>8</extra_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <durability><kind>VOLATILE</kind></durability>
        <reliability>
          <kind>BEST_EFFORT</kind>
          <!-- Never let a full data-sharing pool stall the writer's loop for long. -->
          <max_blocking_time><sec>0</sec><nanosec>1000000</nanosec></max_blocking_time>
        </reliability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_writer>

    <data_reader profile_name="control_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>1</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>1</max_samples_per_instance>
          <allocated_samples>1</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <durability><kind>VOLATILE</kind></durability>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_reader>

    <!-- The readers that must see every sample of a short burst, in order: the observer (its
         estimators integrate every measurement) and the plant (it logs every command). A reader
         whose listener ran late takes the queued samples one by one; KEEP_LAST 8 stays within the
         writer's data-sharing pool (1 + 8 extra samples). The controller keeps KEEP_LAST 1: only
         the newest estimate is worth a command. -->
    <data_reader profile_name="control_reader_in_order">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>8</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>8</max_samples_per_instance>
          <allocated_samples>8</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <durability><kind>VOLATILE</kind></durability>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_reader>

    <!-- The plant's command reader: control_reader_in_order without data-sharing. -->
    <data_reader profile_name="command_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>8</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>8</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>8</max_samples_per_instance>
          <allocated_samples>8</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <durability><kind>VOLATILE</kind></durability>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <!-- No data-sharing into the plant: a data-sharing writer notifies its reader under a mutex
             in shared memory, and a controller killed holding it made the reader's thread throw
             ("owner died") where nothing catches it: the process aborts. The plant must outlive any
             peer, so its commands come over UDPv4 (docs/dds.md, "Transports"). -->
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_reader>

    <!-- ================= reliable control path (not used by the processes: see docs/dds.md) ================= -->
    <!-- Reliable, KEEP_ALL within a preallocated bound (4096 samples, heartbeats every 5 ms); a writer whose history is full of
         unacknowledged samples blocks up to max_blocking_time, then write() returns false. -->
    <data_writer profile_name="lockstep_writer">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos>
          <max_samples>4096</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>4096</max_samples_per_instance>
          <allocated_samples>4096</allocated_samples>
          <extra_samples>8</extra_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <durability><kind>VOLATILE</kind></durability>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><sec>5</sec></max_blocking_time>
        </reliability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
      <!-- Acknowledgements free the history; Fast DDS's 3 s default heartbeat would let
           unacknowledged samples fill it within a fraction of a second at 20k samples/s. -->
      <times><heartbeatPeriod><sec>0</sec><nanosec>5000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_writer>

    <data_reader profile_name="lockstep_reader">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos>
          <max_samples>4096</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>4096</max_samples_per_instance>
          <allocated_samples>4096</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <durability><kind>VOLATILE</kind></durability>
        <reliability><kind>RELIABLE</kind></reliability>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_reader>

    <!-- ================= the plant's sample log to the monitor ================= -->
    <!-- SampleLogBatch (up to 64 records, ~31 KB) from a low-priority thread of the plant, about
         every 10 ms; never from its control loop. Data-sharing on one host (the type is bounded). -->
    <!-- Real time: best effort, newest 64 batches (0.64 s at 1 kHz). A stopped monitor's batches
         are overwritten in the plant's pool; it reports the gap when it resumes. -->
    <data_writer profile_name="sample_log_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>64</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>64</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
          <extra_samples>4</extra_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <durability><kind>VOLATILE</kind></durability>
        <reliability>
          <kind>BEST_EFFORT</kind>
          <max_blocking_time><sec>0</sec><nanosec>1000000</nanosec></max_blocking_time>
        </reliability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_writer>

    <data_reader profile_name="sample_log_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>64</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>64</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <durability><kind>VOLATILE</kind></durability>
        <reliability><kind>BEST_EFFORT</kind></reliability>
        <!-- No data-sharing into the monitor: a plant killed holding a data-sharing mutex would abort
             it before it writes the run's summary (docs/dds.md, "Transports"). -->
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_reader>

    <!-- Lockstep: the log must equal exo-sim's bit for bit, so nothing may be lost. Reliable
         KEEP_ALL within 64 batches; the plant's log thread retries a write that timed out, so a
         slow or stopped monitor slows the run (by design) and never loses a record. -->
    <data_writer profile_name="lockstep_sample_log_writer">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos>
          <max_samples>64</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>64</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
          <extra_samples>4</extra_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <durability><kind>VOLATILE</kind></durability>
        <reliability>
          <kind>RELIABLE</kind>
          <max_blocking_time><sec>0</sec><nanosec>100000000</nanosec></max_blocking_time>
        </reliability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
      <!-- Acknowledgements free the history; Fast DDS's 3 s default heartbeat is far too slow. -->
      <times><heartbeatPeriod><sec>0</sec><nanosec>5000000</nanosec></heartbeatPeriod></times>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_writer>

    <data_reader profile_name="lockstep_sample_log_reader">
      <topic>
        <historyQos><kind>KEEP_ALL</kind></historyQos>
        <resourceLimitsQos>
          <max_samples>64</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>64</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <durability><kind>VOLATILE</kind></durability>
        <reliability><kind>RELIABLE</kind></reliability>
        <!-- Data-sharing in lockstep: over UDP a second system's monitor, matched a moment before it
             refused, once held this reliable KEEP_ALL stream for a whole run (docs/dds.md, "Transports"). -->
        <data_sharing><kind>AUTOMATIC</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_reader>

    <!-- ================= process status (heartbeats) ================= -->
    <!-- Reliable and transient-local so a late monitor/launcher still gets each process's latest
         states; KEEP_LAST never blocks the writer; no data-sharing. -->
    <data_writer profile_name="status_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>4</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>4</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>4</max_samples_per_instance>
          <allocated_samples>4</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <reliability><kind>RELIABLE</kind></reliability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_writer>

    <data_reader profile_name="status_reader">
      <topic>
        <!-- One instance shared by every process's writer: room for several processes' bursts. -->
        <historyQos><kind>KEEP_LAST</kind><depth>64</depth></historyQos>
        <resourceLimitsQos>
          <max_samples>64</max_samples>
          <max_instances>1</max_instances>
          <max_samples_per_instance>64</max_samples_per_instance>
          <allocated_samples>64</allocated_samples>
        </resourceLimitsQos>
      </topic>
      <qos>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <reliability><kind>RELIABLE</kind></reliability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_reader>

    <!-- ================= e-stop: operator -> plant, reliable and transient-local, KEEP_LAST 1 ================= -->
    <data_writer profile_name="estop_writer">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <reliability><kind>RELIABLE</kind></reliability>
        <publishMode><kind>SYNCHRONOUS</kind></publishMode>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_writer>

    <data_reader profile_name="estop_reader">
      <topic>
        <historyQos><kind>KEEP_LAST</kind><depth>1</depth></historyQos>
      </topic>
      <qos>
        <durability><kind>TRANSIENT_LOCAL</kind></durability>
        <reliability><kind>RELIABLE</kind></reliability>
        <data_sharing><kind>OFF</kind></data_sharing>
      </qos>
      <historyMemoryPolicy>PREALLOCATED</historyMemoryPolicy>
    </data_reader>

    <!-- ================= untuned: Fast DDS defaults, for the floor benchmark's comparison ================= -->
    <data_writer profile_name="untuned_writer"/>
    <data_reader profile_name="untuned_reader"/>
  </profiles>
</dds>

rosbag2_bagfile_information:
  version: 9
  storage_identifier: mcap
  duration:
    nanoseconds: 2100000000
  starting_time:
    nanoseconds_since_epoch: 1797552000000000000
  message_count: 631
  topics_with_message_count:
  - topic_metadata:
      name: /operating_point
      type: gearbox_twin_msgs/msg/OperatingPoint
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 10
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_52e6acab4008824aa37c5c94a554736d80e53c824f249d1297acfb962661c761
    message_count: 421
  - topic_metadata:
      name: /measured/bearing_loads
      type: gearbox_twin_msgs/msg/BearingLoads
      serialization_format: cdr
      offered_qos_profiles:
      - history: keep_last
        depth: 10
        reliability: reliable
        durability: volatile
        deadline:
          sec: 9223372036
          nsec: 854775807
        lifespan:
          sec: 9223372036
          nsec: 854775807
        liveliness: automatic
        liveliness_lease_duration:
          sec: 9223372036
          nsec: 854775807
        avoid_ros_namespace_conventions: false
      type_description_hash: RIHS01_391c1b8de33fa1eace6772b05c6e6a47e2d9b421d77d6c38d941d05909ba8ebb
    message_count: 210
  compression_format: ''
  compression_mode: ''
  relative_file_paths:
  - planet1_tangential_25um_0.mcap
  files:
  - path: planet1_tangential_25um_0.mcap
    starting_time:
      nanoseconds_since_epoch: 1797552000000000000
    duration:
      nanoseconds: 2100000000
    message_count: 631
  custom_data:
    gearbox_twin.errors: 'planet_tangential: [25 um]'
    gearbox_twin.input_speed: 1620 rpm
    gearbox_twin.made_by: 'scripts/make-identify-data: simulate --config oh58-4planet (input_speed 1620 rpm) --tier reference --settle 0.1 --duration 2.000 --start-time 2026-12-18T00:00:00Z; measure --seed 12 --noise 0.02 --input-rate 200 --start 0'
    gearbox_twin.preset: oh58-4planet
    gearbox_twin.record_start: 0 s
    gearbox_twin.sensor: 'synthetic: first-order 500 Hz low-pass, white noise σ = 0.02 × mean planet load (370.9 N), seed 12'
    gearbox_twin.tier: reference
    gearbox_twin.time_step: 1e-4 s
  ros_distro: jazzy

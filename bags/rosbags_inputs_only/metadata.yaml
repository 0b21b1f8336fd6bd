rosbag2_bagfile_information:
  compression_format: ''
  compression_mode: ''
  custom_data: null
  duration:
    nanoseconds: 400000000
  files:
  - duration:
      nanoseconds: 400000000
    message_count: 41
    path: rosbags_inputs_only.mcap
    starting_time:
      nanoseconds_since_epoch: 1700000000000000000
  message_count: 41
  relative_file_paths:
  - rosbags_inputs_only.mcap
  ros_distro: rosbags
  starting_time:
    nanoseconds_since_epoch: 1700000000000000000
  storage_identifier: mcap
  topics_with_message_count:
  - message_count: 41
    topic_metadata:
      name: /gearbox/operating_point
      offered_qos_profiles: []
      serialization_format: cdr
      type: gearbox_twin_msgs/msg/OperatingPoint
      type_description_hash: 
        RIHS01_52e6acab4008824aa37c5c94a554736d80e53c824f249d1297acfb962661c761
  version: 9

"""Session log schema: ROS 2 message definitions, topic names, MCAP writer and reader."""

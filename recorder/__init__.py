"""Record teleoperated and evaluated episodes as MCAP files of ROS 2 messages, and read them."""

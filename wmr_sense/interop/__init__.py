"""Import from and export to the robotics ecosystem: SDF worlds, URDF robots, occupancy maps, ROS 2 bags.

Each module imports its heavy libraries (rosbags, pycollada) only when used."""

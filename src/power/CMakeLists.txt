# Power: battery and tether supply models (thesis chapter 7), no ROS.
monoquad_module(power LIBS monoquad_common NODES power_monitor=src/nodes/power_monitor.cpp)

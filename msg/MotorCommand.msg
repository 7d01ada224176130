# Command to the four ESCs (thesis 3.3.1, 3.37). Published by the controller once per IMU
# sample, also while disarmed, so that a lockstep simulator always gets its acknowledgement.
Header header          # stamp: stamp of the /imu/data sample this command answers
float32[4] delta       # normalised PWM command per rotor 1..4 (thesis figure 3.3 numbering), [0, 1]
bool armed             # false: the motors stop whatever delta says

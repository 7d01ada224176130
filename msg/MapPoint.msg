# One VO map point, unscaled, in frame `vision`.
uint64 id
geometry_msgs/Point position     # unscaled VO units, frame vision
float64[9] covariance            # row-major 3x3 of position [VO units^2]
uint32 n_observations            # keyframes that observe the point

# flow node (docs/flow.md): optical-flow velocity from the downward flow camera, gyro
# rotation compensation, scaled by the range finder. The intrinsics come from the flow camera's
# camera_info; the camera's mounting from the URDF (base_link -> flow_camera).
window: 48            # [px] side of the centred window the flow is computed on
grid: 6               # grid x grid tracked points in the window
patch: 9              # [px] Lucas-Kanade patch side (odd)
pyramid_levels: 2     # pyramid levels above the full resolution
max_iterations: 10    # Lucas-Kanade iterations per level
min_eigen: 2.0e-3     # Lucas-Kanade minimum eigenvalue (OpenCV's normalisation): flat patches fail it
min_contrast: 4.0     # [DN] window standard deviation below this: no texture, quality 0
inlier_px: 0.5        # [px] a point's derotated flow within this of the median is an inlier
min_quality: 0.5      # inlier fraction below this: no velocity published
min_range: 0.05       # [m] range readings used (the range finder reports nearer ones as -Inf itself,
max_range: 5.0        #     REP 117: the PX4Flow's sonar from 0.3 m, a time-of-flight sensor from 4 cm)
max_dt: 0.1           # [s] a longer gap between frames restarts the flow
pixel_noise: 0.15     # [px] std of one point's flow, for the published covariance
range_rel_std: 0.02   # relative range error: a velocity error in proportion (covariance)
rotation_rel_std: 0.03  # fraction of the rotation's flow left after the compensation (covariance)
max_range_age: 0.2    # [s] an older range reading is not used
frames:
  body: base_link

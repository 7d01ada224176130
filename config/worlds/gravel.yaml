# A world from an image file shipped by a Debian package (python3-skimage's gravel.png, 512 x
# 512 grey, installed by scripts/install_deps.sh): 2 mm per texel (stones of 2 to 4 cm),
# mirror-tiled 10 x 10 to 10.24 m x 10.24 m. Also the lighting-event example: the scene
# dims to 60 % from 20 s to 30 s with 2 s ramps (a cloud, a light switched off), and a 1.4x
# step at 40 s.
texture:
  image: /usr/lib/python3/dist-packages/skimage/data/gravel.png
  metres_per_pixel: 0.002
  tile: [10, 10]
  centre: [0.0, 0.0]
lighting:
  - {start: 20.0, end: 30.0, gain: 0.6, ramp: 2.0}
  - {start: 40.0, gain: 1.4}

# felis_attention on the quad ToF head (15 Hz fused frames in base_link).
# Th. Table 3.1's lambda = 300 samples per frame is for the thesis's frame rate (up to 45 fps,
# Th. Table A.3); at 15 Hz the same ~13,500 learning samples per second are 900 per frame.
# The region of interest keeps the node budget on the ground the legs reach in the next strides
# (the head sees 4 m ahead): with it the Th. 3.3.6 cuboids are reported within 3 cm in 2-7 frames
# (tests/services/micro/attention/sim_scene_test.cpp runs the cores with this file).
gng:
  lambda: 900
  roi_min: [0.0, -0.6, -2.0]
  roi_max: [1.8, 0.6, 2.0]

base: &b {beta: 0.01, zeta: 0.001}
attitude: *b
list: &l [1, 2, 3]
D: *l
width: 320
height: 240
distortion_model: equidistant

# The paper's eq. 27 as a model file: x = (theta, omega), reflex gains P0 = (2.13, 0.69)
# at tau_b = 0.2 s, the exoskeleton plane at tau_e = 0.1 s with gains (Kpe, Kde) / J.
# Units: s, 1/s, 1/s^2 (the rows are J theta'' = ... divided by J = 60 kg m^2).
A0: [[0, 1], [9.81, 0]]              # n x n: mgl/J = 9.81 1/s^2
E: [[1, 0], [0, 1]]                  # optional, default identity
delays:                              # -313.6 (Kpb, Kdb) / J
  - {tau: 0.2, A: [[0, 0], [-11.13280, -3.60640]]}
neutral: []                          # optional, e.g. [{tau: 0.2, B: [[0, 0], [0, -0.9]]}]
plane: {tau: 0.1, b: [0, 0.016666666666666666], c1: [1, 0], c2: [0, 1]}   # (Kpe, Kde) enter as b (g1 c1 + g2 c2)^T
noise: {b: [0, 0.016666666666666666]}           # optional (default plane.b): a torque at the ankle
output: {c: [1, 0]}                  # optional (default the first state): theta

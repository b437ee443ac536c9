# eq. 27 without the exoskeleton: a model file with no gain plane (for the
# refusals of the commands that need one; tests/bad_inputs.py)
A0: [[0, 1], [9.81, 0]]
delays: [{tau: 0.2, A: [[0, 0], [-11.13280, -3.60640]]}]

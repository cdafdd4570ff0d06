# The controlled walker (walker.models.controlled): hip spring k, push-off P, push-off feedback gain
# kappa. All zero is the paper's model; gamma=0 (level ground) is allowed with a push-off.
name: controlled
hip_stiffness: 0.0
push_off: 0.0
push_off_gain: 0.0

"""What the paper (Ryll & Katzschmann, ICRA 2022, section Experiments) reports, in one place."""

JUMP_PEAK_POSITION_ERROR_M = 0.09  # "a peak norm position error of ||e_p|| ~ 0.09 m", in contact (Fig. 3)
JUMP_PEAK_ATTITUDE_ERROR_DEG = 8.0  # "the peak norm attitude error is ||e_R|| ~ 8 deg", during contact
JUMP_FIRST_TOUCH = "the two back arms, then the front arm"  # "the two soft arms in the back first touch"
JUMP_GRAVITY_FRACTION = 0.3  # the jump's reduced gravity, "g = 30% * 9.81 m/s^2"
TIME_STEP_S = 0.002  # "a timestep of t = 0.002 s"
ENERGY_NORMALIZED_AT_FULL_GRAVITY = 0.70  # Fig. 4: "requiring only 70% energy" at 100% gravity

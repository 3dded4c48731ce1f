# NAO H25 V3.3 robot constants that are NOT in urdf/nao_v33.urdf (geometry and masses live
# only in the URDF). Source ids refer to ../shared/nao/nao_facts.yaml meta.sources.
# Units in key names; SI otherwise.

robot:
  model: NaoH25V33
  urdf: nao_v33.urdf
  joint_count: 26            # JOINT_NAMES incl. LHand/RHand
  dof: 25                    # RHipYawPitch mimics LHipYawPitch (one motor)

fsr:
  # DOC_FSR: 4 cells per foot, range 0..25 N (ALMemory reports kg). Frames of the same names
  # are in the URDF (children of l_ankle / r_ankle, in the sole plane).
  range_n: [0.0, 25.0]
  cells: [LFsrFL, LFsrFR, LFsrRL, LFsrRR, RFsrFL, RFsrFR, RFsrRL, RFsrRR]
  left_cells: [LFsrFL, LFsrFR, LFsrRL, LFsrRR]
  right_cells: [RFsrFL, RFsrFR, RFsrRL, RFsrRR]
  noise_fraction: 0.20       # ~20 % (FSR accuracy figure quoted for the NAO; brief)

sole:
  # BHUMAN soleShape via facts kinematics.foot.sole_outline_left_foot, in the sole frame
  # (x forward, y left); the right foot mirrors y. The URDF foot collision boxes use the same
  # ranges (generated from the same facts).
  left_x_range_m: [-0.05072, 0.09942]
  left_y_range_m: [-0.03877, 0.05002]
  right_x_range_m: [-0.05072, 0.09942]
  right_y_range_m: [-0.05002, 0.03877]
  # Counter-clockwise rectangles [x, y] (support polygon of one foot).
  left_polygon_m: [[0.09942, 0.05002], [-0.05072, 0.05002], [-0.05072, -0.03877], [0.09942, -0.03877]]
  right_polygon_m: [[0.09942, 0.03877], [-0.05072, 0.03877], [-0.05072, -0.05002], [0.09942, -0.05002]]

imu:
  # DOC_INERTIAL (V3.x/V4): 2-axis gyrometer (x, y), ~500 deg/s, 5 % precision;
  # 3-axis accelerometer ~2 g, 1 % precision. Frames accelerometer/gyrometer/imu are in the URDF.
  frame: imu
  gyro_axes: 2
  gyro_range_rad_s: 8.73
  gyro_noise_fraction: 0.05
  accel_axes: 3
  accel_range_m_s2: 19.6
  accel_noise_fraction: 0.01

encoders:
  # Facts sensors.joint_encoders (NOT VERIFIED, commonly quoted): 12-bit magnetic rotary
  # encoders, 4096 counts per turn -> 2*pi/4096 = 0.0015340 rad per count.
  resolution_bits: 12
  resolution_rad: 0.0015339807878856412

timing:
  # DOC_DCM: DCM TargetCycleTime 10 ms (V3.3..V5, NAOqi 1.x/2.x); LoLA 12 ms (V6, NAOqi 2.8).
  dcm_cycle_s: 0.01
  dcm_cycle_v6_s: 0.012

standing_posture:
  # Computed with nao_walk.kinematics.body from the URDF (see test_robot_model / model_info):
  # torso upright, feet flat and parallel (HipPitch + KneePitch + AnklePitch = 0, HipRoll =
  # AnkleRoll = 0), knees bent so that the whole-body CoM is 0.260 m above the sole plane
  # (CoM 8.7 mm ahead of the ankle, sole centre is +24 mm); arms hanging at the sides.
  com_height_above_sole_m: 0.26
  joints_rad:
    HeadYaw: 0.0
    HeadPitch: 0.0
    LShoulderPitch: 1.5708
    LShoulderRoll: 0.15
    LElbowYaw: -1.5708
    LElbowRoll: -0.3
    LWristYaw: 0.0
    LHand: 0.0
    LHipYawPitch: 0.0
    LHipRoll: 0.0
    LHipPitch: -0.3762
    LKneePitch: 0.7524
    LAnklePitch: -0.3762
    LAnkleRoll: 0.0
    RHipYawPitch: 0.0
    RHipRoll: 0.0
    RHipPitch: -0.3762
    RKneePitch: 0.7524
    RAnklePitch: -0.3762
    RAnkleRoll: 0.0
    RShoulderPitch: 1.5708
    RShoulderRoll: -0.15
    RElbowYaw: 1.5708
    RElbowRoll: 0.3
    RWristYaw: 0.0
    RHand: 0.0

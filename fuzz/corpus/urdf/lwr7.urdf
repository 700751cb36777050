<?xml version="1.0"?>
<!--
  lwr7: the default robot of this project. A 7-joint arm of the DLR LWR III / KUKA LWR 4 class.
  It is NOT a manufacturer model: kinematics and ratings follow published data of those arms,
  masses are a plausible split of the published arm weight, and the inertias are estimates from
  geometric primitives (see below). Per-joint elastic-joint parameters are in robot.yaml.

  Sources and reasoning
  * DLR LWR III (Hirzinger et al., "DLR's torque-controlled light weight robot III: are we
    reaching the technological limits now?", ICRA 2002; Albu-Schaeffer, Haddadin, Ott et al.,
    "The DLR lightweight robot: design and control concepts for robots in human environments",
    Industrial Robot 34(5), 2007): 7 revolute joints with alternating axes (roll-pitch-roll-pitch-
    roll-pitch-roll), about 14 kg own weight, 14 kg payload (weight-to-payload about 1:1), Harmonic
    Drive gears, link-side torque sensor in every joint.
  * KUKA LWR 4 / 4+ (the industrial version of the LWR III), commonly used DH lengths:
    base to shoulder (joint 2 axis) 0.31 m, shoulder to elbow (joint 4 axis) 0.40 m, elbow to wrist
    (joint 6 axis) 0.39 m, wrist to flange 0.078 m; joint ranges +-170 deg (joints 1, 3, 5, 7) and
    +-120 deg (joints 2, 4, 6); rated torques 176, 176, 100, 100, 100, 38, 38 Nm (used as the URDF
    effort limits); arm weight about 16 kg, 7 kg payload.
  * Speed limits: joints 1-2 110 deg/s (1.92 rad/s) and joints 3-4 128 deg/s (2.23 rad/s) as
    quoted for the LWR 4+. Wrist joints 5-7: 3.1 rad/s (178 deg/s), a conservative estimate: the
    LWR 4+ wrist is quoted at about 180-204 deg/s (not verified offline here; the public
    kuka-isir/rtt_lwr lwr_description URDF uses 180 deg/s for joint 5).
  * Masses (estimate): links 1..7 = 2.8, 2.8, 2.6, 2.6, 2.0, 1.8, 0.4 kg = 15.0 kg moving, plus a
    0.2 kg tool-flange plate on lwr_tcp = 15.2 kg; the proximal links that carry the big drives
    are heaviest. The fixed base (root) has no inertial: it carries no dynamics. For comparison
    the CAD-derived masses of the public kuka-isir/rtt_lwr URDF are 2.3 kg (links 1-4),
    1.6, 1.5, 0.11 kg, i.e. the same order.
  * Centres of mass (estimate): offset laterally by 20-30 mm (the LWR links are asymmetric, the
    next drive sits off the link axis) and along the link towards the drive it carries.
  * Inertias (estimate): each link is a solid elliptic cylinder of its mass (sizes in the comment
    of each link, length along the arm at q = 0), whose principal axes are then turned by a few
    degrees (0.02-0.5 rad) to stand in for the asymmetric castings; this gives full tensors with
    non-zero products of inertia. Each tensor is about the CoM, in the inertial frame; links 2, 4,
    6 and lwr_tcp give that frame a non-zero rpy (the tensor is expressed accordingly, so it is
    the same body). All tensors are positive definite and satisfy the triangle inequality.
    Order of magnitude check: the CAD inertias of LWR 4 links 2-4 in the kuka-isir/rtt_lwr URDF
    are about 0.014-0.016 kgm^2 transverse and 0.004 kgm^2 axial; links 1-4 here have principal
    moments of 0.015-0.019 kgm^2 transverse and 0.0047-0.0055 kgm^2 axial.

  Frames: at q = 0 the arm stands straight up along the base z axis. Joint axes at q = 0 in the
  base frame: z, -y, z, +y, z, -y, z. Joints 2 and 6 use axis "0 -1 0"; joint 4 uses axis z in a
  link frame turned by -90 deg about x (origin rpy), which gives +y, and joint 5 turns it back,
  so general joint-origin rotations are exercised. lwr_flange_joint (fixed) puts lwr_tcp at the
  flange face (the lwr_link_7 origin, 0.078 m beyond the wrist point).
  Total reach base to flange at q = 0: 0.31 + 0.40 + 0.39 + 0.078 = 1.178 m.
-->
<robot name="lwr7">
  <!-- Root, fixed to the world. No <inertial>: a fixed root carries no dynamics (KDL does not
       support an inertia on the root link). -->
  <link name="lwr_base">
  </link>
  <joint name="lwr_joint_1" type="revolute">
    <parent link="lwr_base"/>
    <child link="lwr_link_1"/>
    <origin xyz="0 0 0.11" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.967059728" upper="2.967059728" effort="176" velocity="1.92"/>
  </joint>
  <!-- lwr_link_1: 2.8 kg; inertia of a solid elliptic cylinder 130x120 mm, length 260 mm, principal
       axes turned by rpy (0.06 -0.03 0.2) rad in base axes at q = 0 -->
  <link name="lwr_link_1">
    <inertial>
      <origin xyz="0.002 0.025 0.125" rpy="0 0 0"/>
      <mass value="2.8"/>
      <inertia ixx="0.018307" ixy="-0.00010006" ixz="0.000217653" iyy="0.0186581" iyz="0.000853184" izz="0.00553664"/>
    </inertial>
  </link>
  <joint name="lwr_joint_2" type="revolute">
    <parent link="lwr_link_1"/>
    <child link="lwr_link_2"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.094395102" upper="2.094395102" effort="176" velocity="1.92"/>
  </joint>
  <!-- lwr_link_2: 2.8 kg; inertia of a solid elliptic cylinder 130x120 mm, length 240 mm, principal
       axes turned by rpy (-0.08 0.02 -0.15) rad in base axes at q = 0; given in an inertial frame
       rotated by rpy (0.1 0 0.3) -->
  <link name="lwr_link_2">
    <inertial>
      <origin xyz="-0.001 -0.03 0.075" rpy="0.1 0 0.3"/>
      <mass value="2.8"/>
      <inertia ixx="0.0160126" ixy="7.77e-05" ixz="-0.0005764" iyy="0.0160266" iyz="-0.00174359" izz="0.00579583"/>
    </inertial>
  </link>
  <joint name="lwr_joint_3" type="revolute">
    <parent link="lwr_link_2"/>
    <child link="lwr_link_3"/>
    <origin xyz="0 0 0.2" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.967059728" upper="2.967059728" effort="100" velocity="2.23"/>
  </joint>
  <!-- lwr_link_3: 2.6 kg; inertia of a solid elliptic cylinder 124x116 mm, length 260 mm, principal
       axes turned by rpy (0.05 0.04 0.25) rad in base axes at q = 0 -->
  <link name="lwr_link_3">
    <inertial>
      <origin xyz="0.001 -0.025 0.125" rpy="0 0 0"/>
      <mass value="2.6"/>
      <inertia ixx="0.0168203" ixy="-5.01471e-05" ixz="-0.000622863" iyy="0.0171077" iyz="0.000482365" izz="0.0047357"/>
    </inertial>
  </link>
  <joint name="lwr_joint_4" type="revolute">
    <parent link="lwr_link_3"/>
    <child link="lwr_link_4"/>
    <origin xyz="0 0 0.2" rpy="-1.5707963267949 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.094395102" upper="2.094395102" effort="100" velocity="2.23"/>
  </joint>
  <!-- lwr_link_4: 2.6 kg; inertia of a solid elliptic cylinder 124x116 mm, length 240 mm, principal
       axes turned by rpy (0.07 -0.05 -0.3) rad in base axes at q = 0; given in an inertial frame
       rotated by rpy (1.5 0.05 0.2); link frame is turned by -90 deg about x (joint 4 origin rpy),
       the arm runs along -y here -->
  <link name="lwr_link_4">
    <inertial>
      <origin xyz="0.0015 -0.075 0.03" rpy="1.5 0.05 0.2"/>
      <mass value="2.6"/>
      <inertia ixx="0.0139974" ixy="-0.000281597" ixz="0.00251265" iyy="0.0147741" iyz="0.00132881" izz="0.00555894"/>
    </inertial>
  </link>
  <joint name="lwr_joint_5" type="revolute">
    <parent link="lwr_link_4"/>
    <child link="lwr_link_5"/>
    <origin xyz="0 -0.2 0" rpy="1.5707963267949 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.967059728" upper="2.967059728" effort="100" velocity="3.1"/>
  </joint>
  <!-- lwr_link_5: 2.0 kg; inertia of a solid elliptic cylinder 116x104 mm, length 240 mm, principal
       axes turned by rpy (0.09 0.02 0.1) rad in base axes at q = 0 -->
  <link name="lwr_link_5">
    <inertial>
      <origin xyz="0 0.02 0.09" rpy="0 0 0"/>
      <mass value="2"/>
      <inertia ixx="0.0109486" ixy="-1.20028e-05" ixz="-0.000229895" iyy="0.0112156" iyz="0.00071881" izz="0.00310377"/>
    </inertial>
  </link>
  <joint name="lwr_joint_6" type="revolute">
    <parent link="lwr_link_5"/>
    <child link="lwr_link_6"/>
    <origin xyz="0 0 0.19" rpy="0 0 0"/>
    <axis xyz="0 -1 0"/>
    <limit lower="-2.094395102" upper="2.094395102" effort="38" velocity="3.1"/>
  </joint>
  <!-- lwr_link_6: 1.8 kg; inertia of a solid elliptic cylinder 120x110 mm, length 140 mm, principal
       axes turned by rpy (-0.05 0.06 0.4) rad in base axes at q = 0; given in an inertial frame
       rotated by rpy (0 -0.1 0.5) -->
  <link name="lwr_link_6">
    <inertial>
      <origin xyz="0.001 -0.006 0.01" rpy="0 -0.1 0.5"/>
      <mass value="1.8"/>
      <inertia ixx="0.00426799" ixy="1.40152e-05" ixz="-0.000214468" iyy="0.00455441" iyz="-7.21666e-05" izz="0.0030201"/>
    </inertial>
  </link>
  <joint name="lwr_joint_7" type="revolute">
    <parent link="lwr_link_6"/>
    <child link="lwr_link_7"/>
    <origin xyz="0 0 0.078" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.967059728" upper="2.967059728" effort="38" velocity="3.1"/>
  </joint>
  <!-- lwr_link_7: 0.4 kg; inertia of a solid elliptic cylinder 80x78 mm, length 30 mm, principal
       axes turned by rpy (0.03 0.02 0.3) rad in base axes at q = 0 -->
  <link name="lwr_link_7">
    <inertial>
      <origin xyz="0.0005 0 -0.015" rpy="0 0 0"/>
      <mass value="0.4"/>
      <inertia ixx="0.000182888" ixy="-2.30711e-06" ixz="3.56274e-06" iyy="0.000189374" iyz="-2.7291e-06" izz="0.000311938"/>
    </inertial>
  </link>
  <joint name="lwr_flange_joint" type="fixed">
    <parent link="lwr_link_7"/>
    <child link="lwr_tcp"/>
    <origin xyz="0 0 0" rpy="0 0 0"/>
  </joint>
  <!-- lwr_tcp: tool-flange adapter plate (light), 0.2 kg; inertia of a solid elliptic cylinder 72x68
       mm, length 20 mm, principal axes turned by rpy (0.02 -0.03 0.5) rad in base axes at q = 0;
       given in an inertial frame rotated by rpy (0 0 0.25) -->
  <link name="lwr_tcp">
    <inertial>
      <origin xyz="0 0.0005 0.012" rpy="0 0 0.25"/>
      <mass value="0.2"/>
      <inertia ixx="6.49308e-05" ixy="-1.64345e-06" ixz="-1.43534e-06" iyy="7.10753e-05" iyz="-1.42123e-06" izz="0.000122527"/>
    </inertial>
  </link>
</robot>

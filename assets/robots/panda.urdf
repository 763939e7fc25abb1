<?xml version="1.0"?>
<!--
  Franka Emika Panda with the Franka Hand, mesh-free, for the armscye digital twin.

  Kinematics: the modified Denavit-Hartenberg parameters of the Franka documentation
  ("Robot and interface specifications": d1 = 0.333, d3 = 0.316, a4 = 0.0825, a5 = -0.0825,
  d5 = 0.384, a7 = 0.088, alpha = 0, -pi/2, pi/2, pi/2, -pi/2, pi/2, pi/2; flange d = 0.107),
  written as URDF joint origins (each link frame is the DH frame of its joint). The hand is
  rotated -pi/4 about the flange z axis; its TCP lies 0.1034 m further along z.

  Limits: Franka documentation. Position [rad], velocity [rad/s], effort [Nm]. The torque-rate
  limit (1000 Nm/s on every joint) has no URDF field; the engine holds it as a constant.

  Inertial parameters of links 1-7 (and the base link 0): the physically feasible set identified by
  C. Gaz, M. Cognetti, A. Oliva, P. Robuffo Giordano, A. De Luca, "Dynamic identification of the
  Franka Emika Panda robot with retrieval of feasible parameters using penalty-based
  optimization", IEEE RA-L 4(4):4147-4154, 2019, in the link (DH) frames; COM [m], mass [kg],
  inertia about the COM [kg m^2]. (Link 1's COM height along its own vertical axis cannot
  influence a fixed-base arm and is not identifiable; some copies list -0.175 instead of -0.04762.)
  Franka Hand: the Franka default end-effector load (m = 0.73 kg, COM (-0.01, 0, 0.03) m in the
  flange frame, I = diag(0.001, 0.0025, 0.0017) kg m^2), lumped on the flange link.

  Collision: primitives (cylinders, spheres, boxes) that envelope each link; no meshes.
-->
<robot name="panda">

  <link name="panda_link0">
    <inertial>
      <origin xyz="-0.041018 -0.00014 0.049974" rpy="0 0 0"/>
      <mass value="0.629769"/>
      <inertia ixx="0.00315" ixy="8.2904e-07" ixz="0.00015" iyy="0.00388" iyz="8.2299e-06"
               izz="0.004285"/>
    </inertial>
    <collision>
      <origin xyz="-0.04 0 0.07" rpy="0 0 0"/>
      <geometry><box size="0.22 0.18 0.14"/></geometry>
    </collision>
  </link>

  <joint name="panda_joint1" type="revolute">
    <parent link="panda_link0"/>
    <child link="panda_link1"/>
    <origin xyz="0 0 0.333" rpy="0 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.1750" effort="87"/>
  </joint>

  <link name="panda_link1">
    <inertial>
      <origin xyz="0.003875 0.002081 -0.04762" rpy="0 0 0"/>
      <mass value="4.970684"/>
      <inertia ixx="0.70337" ixy="-0.000139" ixz="0.006772" iyy="0.70661" iyz="0.019169"
               izz="0.009117"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.1" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.2"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
    </collision>
  </link>

  <joint name="panda_joint2" type="revolute">
    <parent link="panda_link1"/>
    <child link="panda_link2"/>
    <origin xyz="0 0 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-1.7628" upper="1.7628" velocity="2.1750" effort="87"/>
  </joint>

  <link name="panda_link2">
    <inertial>
      <origin xyz="-0.003141 -0.02872 0.003495" rpy="0 0 0"/>
      <mass value="0.646926"/>
      <inertia ixx="0.007962" ixy="-0.003925" ixz="0.010254" iyy="0.02811" iyz="0.000704"
               izz="0.025995"/>
    </inertial>
    <collision>
      <origin xyz="0 -0.08 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.06" length="0.16"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
    </collision>
  </link>

  <joint name="panda_joint3" type="revolute">
    <parent link="panda_link2"/>
    <child link="panda_link3"/>
    <origin xyz="0 -0.316 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.1750" effort="87"/>
  </joint>

  <link name="panda_link3">
    <inertial>
      <origin xyz="0.027518 0.039252 -0.066502" rpy="0 0 0"/>
      <mass value="3.228604"/>
      <inertia ixx="0.037242" ixy="-0.004761" ixz="-0.011396" iyy="0.036155" iyz="-0.012805"
               izz="0.01083"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.08" rpy="0 0 0"/>
      <geometry><cylinder radius="0.06" length="0.16"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.0825 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
    </collision>
  </link>

  <joint name="panda_joint4" type="revolute">
    <parent link="panda_link3"/>
    <child link="panda_link4"/>
    <origin xyz="0.0825 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-3.0718" upper="-0.0698" velocity="2.1750" effort="87"/>
  </joint>

  <link name="panda_link4">
    <inertial>
      <origin xyz="-0.05317 0.104419 0.027454" rpy="0 0 0"/>
      <mass value="3.587895"/>
      <inertia ixx="0.025853" ixy="0.007796" ixz="-0.001332" iyy="0.019552" iyz="0.008641"
               izz="0.028323"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
    </collision>
    <collision>
      <origin xyz="-0.0825 0.08 0" rpy="1.5707963267948966 0 0"/>
      <geometry><cylinder radius="0.055" length="0.16"/></geometry>
    </collision>
  </link>

  <joint name="panda_joint5" type="revolute">
    <parent link="panda_link4"/>
    <child link="panda_link5"/>
    <origin xyz="-0.0825 0.384 0" rpy="-1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.6100" effort="12"/>
  </joint>

  <link name="panda_link5">
    <inertial>
      <origin xyz="-0.011953 0.041065 -0.038437" rpy="0 0 0"/>
      <mass value="1.225946"/>
      <inertia ixx="0.035549" ixy="-0.002117" ixz="-0.004037" iyy="0.029474" iyz="0.000229"
               izz="0.008627"/>
    </inertial>
    <collision>
      <origin xyz="0 0.02 -0.12" rpy="0 0 0"/>
      <geometry><cylinder radius="0.05" length="0.22"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0" rpy="0 0 0"/>
      <geometry><sphere radius="0.06"/></geometry>
    </collision>
  </link>

  <joint name="panda_joint6" type="revolute">
    <parent link="panda_link5"/>
    <child link="panda_link6"/>
    <origin xyz="0 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-0.0175" upper="3.7525" velocity="2.6100" effort="12"/>
  </joint>

  <link name="panda_link6">
    <inertial>
      <origin xyz="0.060149 -0.014117 -0.010517" rpy="0 0 0"/>
      <mass value="1.666555"/>
      <inertia ixx="0.001964" ixy="0.000109" ixz="-0.001158" iyy="0.004354" iyz="0.000341"
               izz="0.005433"/>
    </inertial>
    <collision>
      <origin xyz="0 0 -0.01" rpy="0 0 0"/>
      <geometry><cylinder radius="0.055" length="0.1"/></geometry>
    </collision>
    <collision>
      <origin xyz="0.06 0 0" rpy="0 0 0"/>
      <geometry><box size="0.08 0.09 0.09"/></geometry>
    </collision>
  </link>

  <joint name="panda_joint7" type="revolute">
    <parent link="panda_link6"/>
    <child link="panda_link7"/>
    <origin xyz="0.088 0 0" rpy="1.5707963267948966 0 0"/>
    <axis xyz="0 0 1"/>
    <limit lower="-2.8973" upper="2.8973" velocity="2.6100" effort="12"/>
  </joint>

  <link name="panda_link7">
    <inertial>
      <origin xyz="0.010517 -0.004252 0.061597" rpy="0 0 0"/>
      <mass value="0.735522"/>
      <inertia ixx="0.012516" ixy="-0.000428" ixz="-0.001196" iyy="0.010027" iyz="-0.000741"
               izz="0.004815"/>
    </inertial>
    <collision>
      <origin xyz="0 0 0.04" rpy="0 0 0"/>
      <geometry><cylinder radius="0.045" length="0.13"/></geometry>
    </collision>
  </link>

  <joint name="panda_joint8" type="fixed">
    <parent link="panda_link7"/>
    <child link="panda_link8"/>
    <origin xyz="0 0 0.107" rpy="0 0 0"/>
  </joint>

  <!-- Flange. Carries the lumped Franka Hand load (Franka default end-effector parameters). -->
  <link name="panda_link8">
    <inertial>
      <origin xyz="-0.01 0 0.03" rpy="0 0 0"/>
      <mass value="0.73"/>
      <inertia ixx="0.001" ixy="0" ixz="0" iyy="0.0025" iyz="0" izz="0.0017"/>
    </inertial>
  </link>

  <joint name="panda_hand_joint" type="fixed">
    <parent link="panda_link8"/>
    <child link="panda_hand"/>
    <origin xyz="0 0 0" rpy="0 0 -0.7853981633974483"/>
  </joint>

  <!-- Hand body (about 0.063 x 0.204 x 0.065 m) and the two fingers, as boxes. -->
  <link name="panda_hand">
    <collision>
      <origin xyz="0 0 0.033" rpy="0 0 0"/>
      <geometry><box size="0.063 0.204 0.066"/></geometry>
    </collision>
    <collision>
      <origin xyz="0 0 0.085" rpy="0 0 0"/>
      <geometry><box size="0.025 0.09 0.04"/></geometry>
    </collision>
  </link>

  <joint name="panda_hand_tcp_joint" type="fixed">
    <parent link="panda_hand"/>
    <child link="panda_hand_tcp"/>
    <origin xyz="0 0 0.1034" rpy="0 0 0"/>
  </joint>

  <!-- Tool centre point between the fingertips: franka's EE frame (NE_T_EE) with the hand. -->
  <link name="panda_hand_tcp"/>

</robot>

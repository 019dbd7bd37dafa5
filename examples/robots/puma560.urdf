<?xml version="1.0"?>
<!-- Unimation PUMA 560, kinematics only (a 6R arm with a spherical wrist).
     Numbers: Corke's standard DH table of the PUMA 560 (P. Corke and B. Armstrong-Helouvry, "A search for
     consensus among model parameters reported for the PUMA 560 robot", Proc. IEEE ICRA 1994, pp. 1608-1613, with
     d3 = 150.05 mm as in Corke's later model), as roboticstoolbox-python 1.5.0 gives it (models.DH.Puma560):
     a = 0, 0.4318, 0.0203, 0, 0, 0; d = 0.67183 (26.45 in, the pedestal from the mounting surface to the
     shoulder axis, which the MATLAB toolbox's mdl_puma560 leaves out), 0, 0.15005, 0.4318, 0, 0;
     alpha = pi/2, 0, -pi/2, pi/2, -pi/2, 0; theta offsets 0 (classic DH: frame i = frame i-1 Rz(q_i) Tz(d_i)
     Tx(a_i) Rx(alpha_i)). Joint limits from the same model (after Wang and Chen, IEEE Trans. Robotics and
     Automation 7(4), 1991): -160..160, -45..225, -225..45, -110..170, -100..100, -266..266 deg.
     The source gives no velocity or effort limits; URDF requires the attributes, so they are written as 0 here,
     meaning "not given" (no test or benchmark reads them).
     Frames: every link frame here is parallel to the base at q = 0 (Corke's "qz", the L pose: upper arm along x,
     forearm up), each joint's axis is the DH z axis of the frame before it written in these frames (z1 = z2 =
     z4 = -y, z0 = z3 = z5 = +z), and each origin is a point of that axis, so the joint angles and their signs are
     Corke's (his limits apply as given) and forward kinematics equals the DH table's with no base or tool
     transform: joint 2 at the shoulder (0, 0, d1), joint 3 at a2 along x, joints 4-6 at the wrist centre
     (a3, -d3, d4) from the elbow; the tip, puma_link_6, is DH frame 6 (at the wrist centre, d6 = 0). -->
<robot name="puma560">
  <link name="puma_base_link"/>
  <link name="puma_link_1"/>
  <link name="puma_link_2"/>
  <link name="puma_link_3"/>
  <link name="puma_link_4"/>
  <link name="puma_link_5"/>
  <link name="puma_link_6"/>
  <joint name="puma_joint_1" type="revolute">
    <parent link="puma_base_link"/><child link="puma_link_1"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-2.792526803190927" upper="2.792526803190927" effort="0" velocity="0"/>
  </joint>
  <joint name="puma_joint_2" type="revolute">
    <parent link="puma_link_1"/><child link="puma_link_2"/>
    <origin xyz="0 0 0.67183" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-0.7853981633974483" upper="3.9269908169872414" effort="0" velocity="0"/>
  </joint>
  <joint name="puma_joint_3" type="revolute">
    <parent link="puma_link_2"/><child link="puma_link_3"/>
    <origin xyz="0.4318 0 0" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-3.9269908169872414" upper="0.7853981633974483" effort="0" velocity="0"/>
  </joint>
  <joint name="puma_joint_4" type="revolute">
    <parent link="puma_link_3"/><child link="puma_link_4"/>
    <origin xyz="0.0203 -0.15005 0.4318" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-1.9198621771937625" upper="2.9670597283903604" effort="0" velocity="0"/>
  </joint>
  <joint name="puma_joint_5" type="revolute">
    <parent link="puma_link_4"/><child link="puma_link_5"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 -1 0"/>
    <limit lower="-1.7453292519943295" upper="1.7453292519943295" effort="0" velocity="0"/>
  </joint>
  <joint name="puma_joint_6" type="revolute">
    <parent link="puma_link_5"/><child link="puma_link_6"/>
    <origin xyz="0 0 0" rpy="0 0 0"/><axis xyz="0 0 1"/>
    <limit lower="-4.642575810304916" upper="4.642575810304916" effort="0" velocity="0"/>
  </joint>
</robot>

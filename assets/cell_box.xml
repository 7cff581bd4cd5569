<mujoco model="bayesgrasp_cell">
  <compiler angle="radian"/>

  <option impratio="10" cone="elliptic" iterations="50" ls_iterations="20" noslip_iterations="4"/>

  <statistic extent="1" center="0.4 0 0.3"/>

  <visual>
    <quality shadowsize="2048"/>
    <headlight ambient="0.2 0.2 0.2" diffuse="0.1 0.1 0.1"/>
  </visual>

  <asset>
    <mesh name="obj0_vis0" vertex="-0.03 -0.025 -0.035 -0.03 -0.025 0.035 -0.03 0.025 -0.035 -0.03 0.025 0.035 0.03 -0.025 -0.035 0.03 -0.025 0.035 0.03 0.025 -0.035 0.03 0.025 0.035" face="1 3 0 4 1 0 0 3 2 2 4 0 1 7 3 5 1 4 5 7 1 3 7 2 6 4 2 2 7 6 6 5 4 7 5 6" inertia="shell"/>
  </asset>

  <worldbody>
    <geom name="table" size="0.55 0.6 0.02" pos="0.35 0 -0.02" type="box" friction="0.5" solmix="1000" solref="0.01" solimp="0.95 0.99" rgba="0.78 0.74 0.66 1"/>
    <geom name="floor" size="0 0 1" pos="0 0 -0.75" type="plane" friction="0.5" solmix="1000" solref="0.01" solimp="0.95 0.99" rgba="0.35 0.35 0.38 1"/>
    <camera name="top" quat="0.707107 0 0 -0.707107" pos="0.5 0 0.924" fovy="18.4416"/>
    <camera name="side" quat="0.82126 0.570554 0 0" pos="0.5 -0.95 0.45"/>
    <light name="key" pos="0.6 0.3 1.6" dir="-0.09759 -0.19518 -0.9759" diffuse="0.45 0.45 0.45" specular="0.1 0.1 0.1"/>
    <light name="fill" castshadow="false" pos="0.2 -0.5 1.4" dir="0.188144 0.282216 -0.940721" diffuse="0.15 0.15 0.15" specular="0 0 0"/>
    <body name="ur5_base">
      <geom size="0.075 0.045" pos="0 0 0.045" type="cylinder" contype="0" conaffinity="0" rgba="0.3 0.3 0.33 1"/>
      <body name="link1" gravcomp="1">
        <inertial pos="0 0 0.0445795" mass="3.7" diaginertia="0.00476354 0.00476354 0.004625"/>
        <joint name="shoulder_pan" range="-6.28319 6.28319" actuatorfrcrange="-150 150" actuatorgravcomp="true" armature="0.1" actuatorfrclimited="true"/>
        <geom size="0.04 0.0445795" pos="0 0 0.0445795" quat="0 1 0 0" type="capsule" contype="0" conaffinity="0" rgba="0.55 0.6 0.65 1"/>
        <geom size="0.05 0.05" type="cylinder" contype="0" conaffinity="0" rgba="0.2 0.4 0.75 1"/>
        <body name="link2" pos="0 0 0.089159" quat="0.707107 0.707107 0 0" gravcomp="1">
          <inertial pos="-0.2125 0 0" quat="0.707107 0 -0.707107 0" mass="8.393" diaginertia="0.131578 0.131578 0.0104913"/>
          <joint name="shoulder_lift" range="-6.28319 6.28319" actuatorfrcrange="-150 150" actuatorgravcomp="true" armature="0.1" actuatorfrclimited="true"/>
          <geom size="0.04 0.2125" pos="-0.2125 0 0" quat="0.707107 0 0.707107 0" type="capsule" contype="0" conaffinity="0" rgba="0.55 0.6 0.65 1"/>
          <geom size="0.05 0.05" type="cylinder" contype="0" conaffinity="0" rgba="0.2 0.4 0.75 1"/>
          <body name="link3" pos="-0.425 0 0" gravcomp="1">
            <inertial pos="-0.196125 0 0" quat="0.707107 0 -0.707107 0" mass="2.275" diaginertia="0.0305912 0.0305912 0.00284375"/>
            <joint name="elbow" range="-6.28319 6.28319" actuatorfrcrange="-150 150" actuatorgravcomp="true" armature="0.1" actuatorfrclimited="true"/>
            <geom size="0.04 0.196125" pos="-0.196125 0 0" quat="0.707107 0 0.707107 0" type="capsule" contype="0" conaffinity="0" rgba="0.55 0.6 0.65 1"/>
            <geom size="0.05 0.05" type="cylinder" contype="0" conaffinity="0" rgba="0.2 0.4 0.75 1"/>
            <body name="link4" pos="-0.39225 0 0" gravcomp="1">
              <inertial pos="0 0 0.054575" mass="1.219" diaginertia="0.00169784 0.00169784 0.0009752"/>
              <joint name="wrist_1" range="-6.28319 6.28319" actuatorfrcrange="-28 28" actuatorgravcomp="true" armature="0.1" actuatorfrclimited="true"/>
              <geom size="0.032 0.054575" pos="0 0 0.054575" quat="0 1 0 0" type="capsule" contype="0" conaffinity="0" rgba="0.55 0.6 0.65 1"/>
              <geom size="0.04 0.04" type="cylinder" contype="0" conaffinity="0" rgba="0.2 0.4 0.75 1"/>
              <body name="link5" pos="0 0 0.10915" quat="0.707107 0.707107 0 0" gravcomp="1">
                <inertial pos="0 0 0.047325" mass="1.219" diaginertia="0.00139765 0.00139765 0.0009752"/>
                <joint name="wrist_2" range="-6.28319 6.28319" actuatorfrcrange="-28 28" actuatorgravcomp="true" armature="0.1" actuatorfrclimited="true"/>
                <geom size="0.032 0.047325" pos="0 0 0.047325" quat="0 1 0 0" type="capsule" contype="0" conaffinity="0" rgba="0.55 0.6 0.65 1"/>
                <geom size="0.04 0.04" type="cylinder" contype="0" conaffinity="0" rgba="0.2 0.4 0.75 1"/>
                <body name="link6" pos="0 0 0.09465" quat="0.707107 -0.707107 0 0" gravcomp="1">
                  <inertial pos="0 0 0.04115" mass="0.1879" diaginertia="0.000181218 0.000181218 0.00015032"/>
                  <joint name="wrist_3" range="-6.28319 6.28319" actuatorfrcrange="-28 28" actuatorgravcomp="true" armature="0.1" actuatorfrclimited="true"/>
                  <geom size="0.032 0.04115" pos="0 0 0.04115" quat="0 1 0 0" type="capsule" contype="0" conaffinity="0" rgba="0.55 0.6 0.65 1"/>
                  <geom size="0.04 0.04" type="cylinder" contype="0" conaffinity="0" rgba="0.2 0.4 0.75 1"/>
                  <body name="flange" pos="0 0 0.0823">
                    <body name="gripper" gravcomp="1">
                      <geom name="gripper_housing" size="0.03 0.05 0.0445" pos="0 0 0.0445" type="box" solmix="1000" solref="0.01" solimp="0.95 0.99" rgba="0.15 0.15 0.17 1" mass="0.74"/>
                      <site name="tcp" size="0.004" pos="0 0 0.145" group="4" rgba="1 0 0 0.5"/>
                      <body name="left_finger" pos="0 0.0425 0" gravcomp="1">
                        <joint name="left_finger_slide" type="slide" solreflimit="0.004" range="0 0.042" armature="0.01" axis="0 -1 0"/>
                        <geom name="left_finger_link" size="0.011 0.004 0.0375" pos="0 0.01 0.1265" type="box" solmix="1000" solref="0.01" solimp="0.95 0.99" rgba="0.2 0.2 0.22 1" mass="0.08"/>
                        <geom name="left_pad" size="0.011 0.003 0.019" pos="0 0.003 0.145" type="box" contype="0" conaffinity="0" rgba="0.1 0.1 0.1 1" mass="0"/>
                        <geom name="left_takkstrip" size="0.004 0.0005 0.02" pos="0 -0.0005 0.145" type="box" contype="0" conaffinity="0" rgba="0.85 0.55 0.1 1" mass="0"/>
                        <site name="left_pad_face" size="0.002" pos="0 0 0.145" group="4"/>
                        <body name="left_pad_contact" pos="0 0 0.145">
                          <geom name="left_pad_e0" size="0.008" pos="-0.002 0.008 -0.016" contype="0" conaffinity="0" group="3" rgba="0.9 0.3 0.1 0.5" mass="0"/>
                          <geom name="left_pad_e1" size="0.008" pos="0.002 0.008 -0.016" contype="0" conaffinity="0" group="3" rgba="0.9 0.3 0.1 0.5" mass="0"/>
                          <geom name="left_pad_e2" size="0.008" pos="-0.002 0.008 -0.012" contype="0" conaffinity="0" group="3" rgba="0.9 0.3 0.1 0.5" mass="0"/>
                          <geom name="left_pad_e3" size="0.008" pos="0.002 0.008 -0.012" contype="0" conaffinity="0" group="3" rgba="0.9 0.3 0.1 0.5" mass="0"/>
                          <geom name="left_pad_e4" size="0.008" pos="-0.002 0.008 -0.008" contype="0" conaffinity="0" group="3" rgba="0.9 0.3 0.1 0.5" mass="0"/>
                          <geom name="left_pad_e5" size="0.008" pos="0.002 0.008 -0.008" contype="0" conaffinity="0" group="3" rgba="0.9 0.3 0.1 0.5" mass="0"/>
                          <geom name="left_pad_e6" size="0.008" pos="-0.002 0.008 -0.004" contype="0" conaffinity="0" group="3" rgba="0.9 0.3 0.1 0.5" mass="0"/>
                          <geom name="left_pad_e7" size="0.008" pos="0.002 0.008 -0.004" contype="0" conaffinity="0" group="3" rgba="0.9 0.3 0.1 0.5" mass="0"/>
                          <geom name="left_pad_e8" size="0.008" pos="-0.002 0.008 0" contype="0" conaffinity="0" group="3" rgba="0.9 0.3 0.1 0.5" mass="0"/>
                          <geom name="left_pad_e9" size="0.008" pos="0.002 0.008 0" contype="0" conaffinity="0" group="3" rgba="0.9 0.3 0.1 0.5" mass="0"/>
                          <geom name="left_pad_e10" size="0.008" pos="-0.002 0.008 0.004" contype="0" conaffinity="0" group="3" rgba="0.9 0.3 0.1 0.5" mass="0"/>
                          <geom name="left_pad_e11" size="0.008" pos="0.002 0.008 0.004" contype="0" conaffinity="0" group="3" rgba="0.9 0.3 0.1 0.5" mass="0"/>
                          <geom name="left_pad_e12" size="0.008" pos="-0.002 0.008 0.008" contype="0" conaffinity="0" group="3" rgba="0.9 0.3 0.1 0.5" mass="0"/>
                          <geom name="left_pad_e13" size="0.008" pos="0.002 0.008 0.008" contype="0" conaffinity="0" group="3" rgba="0.9 0.3 0.1 0.5" mass="0"/>
                          <geom name="left_pad_e14" size="0.008" pos="-0.002 0.008 0.012" contype="0" conaffinity="0" group="3" rgba="0.9 0.3 0.1 0.5" mass="0"/>
                          <geom name="left_pad_e15" size="0.008" pos="0.002 0.008 0.012" contype="0" conaffinity="0" group="3" rgba="0.9 0.3 0.1 0.5" mass="0"/>
                          <geom name="left_pad_e16" size="0.008" pos="-0.002 0.008 0.016" contype="0" conaffinity="0" group="3" rgba="0.9 0.3 0.1 0.5" mass="0"/>
                          <geom name="left_pad_e17" size="0.008" pos="0.002 0.008 0.016" contype="0" conaffinity="0" group="3" rgba="0.9 0.3 0.1 0.5" mass="0"/>
                        </body>
                      </body>
                      <body name="right_finger" pos="0 -0.0425 0" gravcomp="1">
                        <joint name="right_finger_slide" type="slide" solreflimit="0.004" range="0 0.042" armature="0.01" axis="0 1 0"/>
                        <geom name="right_finger_link" size="0.011 0.004 0.0375" pos="0 -0.01 0.1265" type="box" solmix="1000" solref="0.01" solimp="0.95 0.99" rgba="0.2 0.2 0.22 1" mass="0.08"/>
                        <geom name="right_pad" size="0.011 0.003 0.019" pos="0 -0.003 0.145" type="box" contype="0" conaffinity="0" rgba="0.1 0.1 0.1 1" mass="0"/>
                        <site name="right_pad_face" size="0.002" pos="0 0 0.145" group="4"/>
                        <body name="right_pad_contact" pos="0 0 0.145">
                          <geom name="right_pad_e0" size="0.008" pos="-0.008 -0.008 -0.016" contype="0" conaffinity="0" group="3" rgba="0.9 0.3 0.1 0.5" mass="0"/>
                          <geom name="right_pad_e1" size="0.008" pos="0 -0.008 -0.016" contype="0" conaffinity="0" group="3" rgba="0.9 0.3 0.1 0.5" mass="0"/>
                          <geom name="right_pad_e2" size="0.008" pos="0.008 -0.008 -0.016" contype="0" conaffinity="0" group="3" rgba="0.9 0.3 0.1 0.5" mass="0"/>
                          <geom name="right_pad_e3" size="0.008" pos="-0.008 -0.008 -0.008" contype="0" conaffinity="0" group="3" rgba="0.9 0.3 0.1 0.5" mass="0"/>
                          <geom name="right_pad_e4" size="0.008" pos="0 -0.008 -0.008" contype="0" conaffinity="0" group="3" rgba="0.9 0.3 0.1 0.5" mass="0"/>
                          <geom name="right_pad_e5" size="0.008" pos="0.008 -0.008 -0.008" contype="0" conaffinity="0" group="3" rgba="0.9 0.3 0.1 0.5" mass="0"/>
                          <geom name="right_pad_e6" size="0.008" pos="-0.008 -0.008 0" contype="0" conaffinity="0" group="3" rgba="0.9 0.3 0.1 0.5" mass="0"/>
                          <geom name="right_pad_e7" size="0.008" pos="0 -0.008 0" contype="0" conaffinity="0" group="3" rgba="0.9 0.3 0.1 0.5" mass="0"/>
                          <geom name="right_pad_e8" size="0.008" pos="0.008 -0.008 0" contype="0" conaffinity="0" group="3" rgba="0.9 0.3 0.1 0.5" mass="0"/>
                          <geom name="right_pad_e9" size="0.008" pos="-0.008 -0.008 0.008" contype="0" conaffinity="0" group="3" rgba="0.9 0.3 0.1 0.5" mass="0"/>
                          <geom name="right_pad_e10" size="0.008" pos="0 -0.008 0.008" contype="0" conaffinity="0" group="3" rgba="0.9 0.3 0.1 0.5" mass="0"/>
                          <geom name="right_pad_e11" size="0.008" pos="0.008 -0.008 0.008" contype="0" conaffinity="0" group="3" rgba="0.9 0.3 0.1 0.5" mass="0"/>
                          <geom name="right_pad_e12" size="0.008" pos="-0.008 -0.008 0.016" contype="0" conaffinity="0" group="3" rgba="0.9 0.3 0.1 0.5" mass="0"/>
                          <geom name="right_pad_e13" size="0.008" pos="0 -0.008 0.016" contype="0" conaffinity="0" group="3" rgba="0.9 0.3 0.1 0.5" mass="0"/>
                          <geom name="right_pad_e14" size="0.008" pos="0.008 -0.008 0.016" contype="0" conaffinity="0" group="3" rgba="0.9 0.3 0.1 0.5" mass="0"/>
                        </body>
                      </body>
                    </body>
                  </body>
                </body>
              </body>
            </body>
          </body>
        </body>
      </body>
    </body>
    <body name="obj0" pos="2 2 0.5">
      <inertial pos="0 0 0" quat="-0.5 0.5 0.5 0.5" mass="0.2" diaginertia="0.000101667 0.000123333 0.000141667"/>
      <joint name="obj0_free" type="free"/>
      <geom name="obj0_col0" size="0.03 0.025 0.035" type="box" condim="4" group="3" friction="0.3" rgba="0.6 0.6 0.6 1" mass="0"/>
      <geom name="obj0_vis0" quat="1 0 0 0" type="mesh" contype="0" conaffinity="0" rgba="0.85 0.55 0.25 1" mass="0" mesh="obj0_vis0"/>
    </body>
  </worldbody>

  <contact>
    <pair geom1="table" geom2="left_pad_e0" condim="4" friction="0.5 0.5 0.000942809 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="left_pad_e0" geom2="obj0_col0" condim="4" friction="0.6 0.6 0.00113137 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="table" geom2="left_pad_e1" condim="4" friction="0.5 0.5 0.000942809 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="left_pad_e1" geom2="obj0_col0" condim="4" friction="0.6 0.6 0.00113137 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="table" geom2="left_pad_e2" condim="4" friction="0.5 0.5 0.000942809 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="left_pad_e2" geom2="obj0_col0" condim="4" friction="0.6 0.6 0.00113137 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="table" geom2="left_pad_e3" condim="4" friction="0.5 0.5 0.000942809 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="left_pad_e3" geom2="obj0_col0" condim="4" friction="0.6 0.6 0.00113137 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="table" geom2="left_pad_e4" condim="4" friction="0.5 0.5 0.000942809 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="left_pad_e4" geom2="obj0_col0" condim="4" friction="0.6 0.6 0.00113137 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="table" geom2="left_pad_e5" condim="4" friction="0.5 0.5 0.000942809 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="left_pad_e5" geom2="obj0_col0" condim="4" friction="0.6 0.6 0.00113137 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="table" geom2="left_pad_e6" condim="4" friction="0.5 0.5 0.000942809 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="left_pad_e6" geom2="obj0_col0" condim="4" friction="0.6 0.6 0.00113137 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="table" geom2="left_pad_e7" condim="4" friction="0.5 0.5 0.000942809 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="left_pad_e7" geom2="obj0_col0" condim="4" friction="0.6 0.6 0.00113137 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="table" geom2="left_pad_e8" condim="4" friction="0.5 0.5 0.000942809 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="left_pad_e8" geom2="obj0_col0" condim="4" friction="0.6 0.6 0.00113137 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="table" geom2="left_pad_e9" condim="4" friction="0.5 0.5 0.000942809 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="left_pad_e9" geom2="obj0_col0" condim="4" friction="0.6 0.6 0.00113137 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="table" geom2="left_pad_e10" condim="4" friction="0.5 0.5 0.000942809 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="left_pad_e10" geom2="obj0_col0" condim="4" friction="0.6 0.6 0.00113137 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="table" geom2="left_pad_e11" condim="4" friction="0.5 0.5 0.000942809 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="left_pad_e11" geom2="obj0_col0" condim="4" friction="0.6 0.6 0.00113137 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="table" geom2="left_pad_e12" condim="4" friction="0.5 0.5 0.000942809 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="left_pad_e12" geom2="obj0_col0" condim="4" friction="0.6 0.6 0.00113137 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="table" geom2="left_pad_e13" condim="4" friction="0.5 0.5 0.000942809 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="left_pad_e13" geom2="obj0_col0" condim="4" friction="0.6 0.6 0.00113137 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="table" geom2="left_pad_e14" condim="4" friction="0.5 0.5 0.000942809 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="left_pad_e14" geom2="obj0_col0" condim="4" friction="0.6 0.6 0.00113137 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="table" geom2="left_pad_e15" condim="4" friction="0.5 0.5 0.000942809 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="left_pad_e15" geom2="obj0_col0" condim="4" friction="0.6 0.6 0.00113137 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="table" geom2="left_pad_e16" condim="4" friction="0.5 0.5 0.000942809 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="left_pad_e16" geom2="obj0_col0" condim="4" friction="0.6 0.6 0.00113137 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="table" geom2="left_pad_e17" condim="4" friction="0.5 0.5 0.000942809 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="left_pad_e17" geom2="obj0_col0" condim="4" friction="0.6 0.6 0.00113137 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="table" geom2="right_pad_e0" condim="4" friction="0.5 0.5 0.000942809 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="right_pad_e0" geom2="obj0_col0" condim="4" friction="0.6 0.6 0.00113137 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="table" geom2="right_pad_e1" condim="4" friction="0.5 0.5 0.000942809 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="right_pad_e1" geom2="obj0_col0" condim="4" friction="0.6 0.6 0.00113137 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="table" geom2="right_pad_e2" condim="4" friction="0.5 0.5 0.000942809 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="right_pad_e2" geom2="obj0_col0" condim="4" friction="0.6 0.6 0.00113137 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="table" geom2="right_pad_e3" condim="4" friction="0.5 0.5 0.000942809 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="right_pad_e3" geom2="obj0_col0" condim="4" friction="0.6 0.6 0.00113137 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="table" geom2="right_pad_e4" condim="4" friction="0.5 0.5 0.000942809 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="right_pad_e4" geom2="obj0_col0" condim="4" friction="0.6 0.6 0.00113137 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="table" geom2="right_pad_e5" condim="4" friction="0.5 0.5 0.000942809 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="right_pad_e5" geom2="obj0_col0" condim="4" friction="0.6 0.6 0.00113137 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="table" geom2="right_pad_e6" condim="4" friction="0.5 0.5 0.000942809 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="right_pad_e6" geom2="obj0_col0" condim="4" friction="0.6 0.6 0.00113137 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="table" geom2="right_pad_e7" condim="4" friction="0.5 0.5 0.000942809 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="right_pad_e7" geom2="obj0_col0" condim="4" friction="0.6 0.6 0.00113137 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="table" geom2="right_pad_e8" condim="4" friction="0.5 0.5 0.000942809 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="right_pad_e8" geom2="obj0_col0" condim="4" friction="0.6 0.6 0.00113137 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="table" geom2="right_pad_e9" condim="4" friction="0.5 0.5 0.000942809 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="right_pad_e9" geom2="obj0_col0" condim="4" friction="0.6 0.6 0.00113137 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="table" geom2="right_pad_e10" condim="4" friction="0.5 0.5 0.000942809 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="right_pad_e10" geom2="obj0_col0" condim="4" friction="0.6 0.6 0.00113137 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="table" geom2="right_pad_e11" condim="4" friction="0.5 0.5 0.000942809 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="right_pad_e11" geom2="obj0_col0" condim="4" friction="0.6 0.6 0.00113137 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="table" geom2="right_pad_e12" condim="4" friction="0.5 0.5 0.000942809 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="right_pad_e12" geom2="obj0_col0" condim="4" friction="0.6 0.6 0.00113137 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="table" geom2="right_pad_e13" condim="4" friction="0.5 0.5 0.000942809 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="right_pad_e13" geom2="obj0_col0" condim="4" friction="0.6 0.6 0.00113137 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="table" geom2="right_pad_e14" condim="4" friction="0.5 0.5 0.000942809 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <pair geom1="right_pad_e14" geom2="obj0_col0" condim="4" friction="0.6 0.6 0.00113137 0 0" solref="0.004" solimp="0.95 0.99" margin="0.001"/>
    <exclude body1="left_finger" body2="right_finger"/>
  </contact>

  <tendon>
    <fixed name="grip" springlength="0">
      <joint joint="left_finger_slide" coef="1"/>
      <joint joint="right_finger_slide" coef="1"/>
    </fixed>
  </tendon>

  <equality>
    <joint name="finger_coupling" joint1="left_finger_slide" joint2="right_finger_slide"/>
  </equality>

  <actuator>
    <general name="shoulder_pan_pos" joint="shoulder_pan" ctrlrange="-6.28319 6.28319" input="pos" biastype="affine" gainprm="2000" biasprm="0 -2000"/>
    <general name="shoulder_pan_vel" joint="shoulder_pan" ctrlrange="-3.14159 3.14159" input="vel" biastype="affine" gainprm="400" biasprm="0 0 -400"/>
    <general name="shoulder_lift_pos" joint="shoulder_lift" ctrlrange="-6.28319 6.28319" input="pos" biastype="affine" gainprm="2000" biasprm="0 -2000"/>
    <general name="shoulder_lift_vel" joint="shoulder_lift" ctrlrange="-3.14159 3.14159" input="vel" biastype="affine" gainprm="400" biasprm="0 0 -400"/>
    <general name="elbow_pos" joint="elbow" ctrlrange="-6.28319 6.28319" input="pos" biastype="affine" gainprm="2000" biasprm="0 -2000"/>
    <general name="elbow_vel" joint="elbow" ctrlrange="-3.14159 3.14159" input="vel" biastype="affine" gainprm="400" biasprm="0 0 -400"/>
    <general name="wrist_1_pos" joint="wrist_1" ctrlrange="-6.28319 6.28319" input="pos" biastype="affine" gainprm="500" biasprm="0 -500"/>
    <general name="wrist_1_vel" joint="wrist_1" ctrlrange="-3.14159 3.14159" input="vel" biastype="affine" gainprm="60" biasprm="0 0 -60"/>
    <general name="wrist_2_pos" joint="wrist_2" ctrlrange="-6.28319 6.28319" input="pos" biastype="affine" gainprm="500" biasprm="0 -500"/>
    <general name="wrist_2_vel" joint="wrist_2" ctrlrange="-3.14159 3.14159" input="vel" biastype="affine" gainprm="60" biasprm="0 0 -60"/>
    <general name="wrist_3_pos" joint="wrist_3" ctrlrange="-6.28319 6.28319" input="pos" biastype="affine" gainprm="500" biasprm="0 -500"/>
    <general name="wrist_3_vel" joint="wrist_3" ctrlrange="-3.14159 3.14159" input="vel" biastype="affine" gainprm="60" biasprm="0 0 -60"/>
    <general name="grip" tendon="grip" ctrlrange="-0.01 0.094" forcelimited="true" forcerange="-20 20" input="pos" biastype="affine" gainprm="10000" biasprm="0 -10000 -40"/>
  </actuator>

  <sensor>
    <contact body1="left_pad_contact" num="36" data="found force torque pos normal tangent" name="tactile_pad"/>
  </sensor>
</mujoco>

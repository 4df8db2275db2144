<!--
  Baleka single-leg hopper on its vertical linear guide (UCT Mechatronics Lab, 2016).

  Conventions (see README "Model"):
  - The leg moves in the world x-z plane; motor axes lie along world y.
  - joint `slider`: vertical slide of the body; its value is the height of site `hip`
    (midpoint between the motor axes) above the floor, in metres.
  - joints `phi1`, `phi2`: the motor hinges; their values ARE the thesis angles in radians
    (measured from +z to the upper link, pi with the leg straight down).
  - joints `knee1`, `knee2`: passive; 0 with the lower link in line with the upper link,
    positive bending inward. Limits are the hard stops at r = 0.16 m and r = 0.44 m
    (just inside the singular ends r = 0.15 and 0.45 m).
  - The XML pose is the leg straight down (phi = pi, knees 0, r = 0.45 m), where the
    closed chain is exactly closed: both lower-link tips sit at (0, 0, -0.45) relative
    to the hip in exact arithmetic, so the `footloop` connect compiles with no error.
    The simulator always sets a consistent initial state before stepping.
  - Masses: thesis table 6.2 (SolidWorks split), placed as in the project's reading of
    the CAD; the body carries the rest of the 2.2 kg. Each part is a geom with its mass,
    so MuJoCo computes the inertias. Parameters (motor spacing d, masses, frictions) are
    applied at load time by baleka::Plant.
-->
<mujoco model="baleka">
  <compiler angle="radian" autolimits="true" inertiafromgeom="true"/>
  <!-- timestep, integrator, cone, solver and the constraints' solref are set by baleka::Plant
       from the physics.* keys (docs/physics.md); collision: only the pairs declared below -->
  <option timestep="0.0002" integrator="Euler" cone="elliptic" impratio="10" gravity="0 0 -9.81"
          collision="predefined"/>
  <size nconmax="50" njmax="100"/>
  <visual>
    <global offwidth="640" offheight="480"/>
    <quality shadowsize="2048"/>
  </visual>

  <default>
    <geom contype="0" conaffinity="0" mass="0"/>
    <default class="link"><geom type="capsule" size="0.008" rgba="0.20 0.40 0.80 1"/></default>
    <default class="pin"><geom type="sphere" size="0.012" rgba="0.85 0.85 0.85 1"/></default>
    <!-- the floor contacts' parameters, once, for the declared pairs below (the geoms in this
         class are the ones that touch the floor) -->
    <default class="contact">
      <pair condim="3" friction="1 1 0.005 0.0001 0.0001" solref="0.0004 1" solimp="0.95 0.99 0.001"/>
    </default>
    <default class="visual"><geom group="1" rgba="0.55 0.55 0.6 1"/></default>
  </default>

  <asset>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.25 0.26 0.28" rgb2="0.35 0.36 0.38"
             width="256" height="256"/>
    <material name="grid" texture="grid" texrepeat="8 8" reflectance="0.05"/>
  </asset>

  <worldbody>
    <light name="key" pos="0.6 -1.2 2.0" dir="-0.3 0.6 -1" diffuse="0.8 0.8 0.8" castshadow="true"/>
    <light name="fill" pos="-1 1 1.5" dir="0.5 -0.5 -1" diffuse="0.3 0.3 0.3" castshadow="false"/>
    <geom name="floor" class="contact" type="plane" size="2 2 0.05" conaffinity="1" material="grid"/>
    <!-- igus DryLin rail: visual only, 0.6 m of usable travel above the standing height -->
    <geom name="rail" class="visual" type="box" pos="0 0.09 0.55" size="0.012 0.01 0.55"/>
    <geom name="rail_foot" class="visual" type="box" pos="0 0.09 0.01" size="0.08 0.04 0.01"/>

    <camera name="side" pos="0 -1.7 0.45" xyaxes="1 0 0 0 0 1" fovy="45"/>
    <camera name="front" pos="1.7 0 0.45" xyaxes="0 1 0 0 0 1" fovy="45"/>

    <body name="body" pos="0 0 0.6">
      <!-- Coulomb friction of the guide: 0.66 N = 2.2 kg x (9.81 - 9.51) m/s^2 (sec. 6.4.1) -->
      <joint name="slider" type="slide" axis="0 0 1" ref="0.6" frictionloss="0.66"/>
      <site name="hip" size="0.01" rgba="1 0.3 0.3 1"/>
      <!-- body parts (kg): stators 2 x 0.42456, plate 0.37886, carriage 0.10037,
           drives 2 x 0.1239, drive cards 2 x 0.0507, rest to 2.2 kg 0.05692 -->
      <geom name="plate" class="contact" type="box" pos="0 0.055 0" size="0.07 0.005 0.06"
            contype="1" mass="0.37886" rgba="0.75 0.75 0.78 1"/>
      <geom name="stator1" type="cylinder" pos="0 -0.045 0" euler="1.5707963267948966 0 0"
            size="0.0435 0.016" mass="0.42456" rgba="0.15 0.15 0.15 1"/>
      <geom name="stator2" type="cylinder" pos="0 0.03 0" euler="1.5707963267948966 0 0"
            size="0.0435 0.016" mass="0.42456" rgba="0.15 0.15 0.15 1"/>
      <geom name="carriage" type="box" pos="0 0.075 0" size="0.03 0.012 0.03" mass="0.10037"
            rgba="0.9 0.5 0.1 1"/>
      <geom name="drive1" type="box" pos="-0.05 0.075 0.07" size="0.025 0.01 0.02"
            mass="0.1746" rgba="0.1 0.5 0.2 1"/>
      <geom name="drive2" type="box" pos="0.05 0.075 0.07" size="0.025 0.01 0.02"
            mass="0.1746" rgba="0.1 0.5 0.2 1"/>
      <geom name="wiring" type="box" pos="0 0.075 0.04" size="0.02 0.005 0.01" mass="0.05692"
            rgba="0.3 0.3 0.3 1"/>

      <!-- motor 1 branch (world -x side when bent); +phi1 turns the link from +z toward -x -->
      <body name="upper1" pos="0 0 0">
        <joint name="phi1" type="hinge" axis="0 -1 0" ref="3.141592653589793"
               range="0.3490658503988659 3.4033920413889427" armature="3.424e-4"/>
        <geom name="motor_joint1" class="pin" pos="0 -0.02 0" size="0.02" mass="0.05055"/>
        <geom name="l1_1" class="link" fromto="0 -0.02 0  0 -0.02 -0.15" mass="0.01281"/>
        <geom name="knee_pin1a" class="pin" pos="0 -0.02 -0.15" mass="0.03983"/>
        <geom name="washer1" class="pin" pos="0 -0.015 -0.15" size="0.006" mass="0.00241"/>
        <body name="lower1" pos="0 0 -0.15">
          <joint name="knee1" type="hinge" axis="0 -1 0" ref="0"
                 range="0.4484710016910394 2.8783664479207496" solreflimit="0.005 1"/>
          <geom name="knee_pin1b" class="pin" pos="0 -0.01 0" mass="0.03983"/>
          <geom name="l2_1" class="link" fromto="0 -0.01 0  0 -0.01 -0.3" mass="0.0464"/>
          <!-- foot: joint 0.03983 + foot joint 0.03963 + washer 0.00241, split over both tips -->
          <geom name="foot" class="contact" type="sphere" size="0.02" pos="0 0 -0.3"
                contype="1" mass="0.040935" rgba="0.1 0.1 0.1 1"/>
          <site name="foot" pos="0 0 -0.3" size="0.006" rgba="1 0.3 0.3 1"/>
        </body>
      </body>

      <!-- motor 2 branch, mirrored: +phi2 turns the link from +z toward +x -->
      <body name="upper2" pos="0 0 0">
        <joint name="phi2" type="hinge" axis="0 1 0" ref="3.141592653589793"
               range="0.3490658503988659 3.4033920413889427" armature="3.424e-4"/>
        <geom name="motor_joint2" class="pin" pos="0 0.02 0" size="0.02" mass="0.05055"/>
        <geom name="l1_2" class="link" fromto="0 0.02 0  0 0.02 -0.15" mass="0.01281"/>
        <geom name="knee_pin2a" class="pin" pos="0 0.02 -0.15" mass="0.03983"/>
        <geom name="washer2" class="pin" pos="0 0.015 -0.15" size="0.006" mass="0.00241"/>
        <body name="lower2" pos="0 0 -0.15">
          <!-- no limit here: knee1's stop holds the whole closed chain (a second, redundant
               stop would fight the loop closure) -->
          <joint name="knee2" type="hinge" axis="0 1 0" ref="0"/>
          <geom name="knee_pin2b" class="pin" pos="0 0.01 0" mass="0.03983"/>
          <geom name="l2_2" class="link" fromto="0 0.01 0  0 0.01 -0.3" mass="0.0464"/>
          <geom name="foot2_mass" class="pin" pos="0 0 -0.3" size="0.014" mass="0.040935"/>
          <site name="foot2" pos="0 0 -0.3" size="0.004" rgba="0.3 1 0.3 1"/>
        </body>
      </body>
    </body>
  </worldbody>

  <!-- The only contacts: the foot and the body's plate on the floor. Declared as pairs, so
       that MuJoCo skips its broadphase over every geom (option collision="predefined"). -->
  <contact>
    <pair name="foot_floor" class="contact" geom1="floor" geom2="foot"/>
    <pair name="plate_floor" class="contact" geom1="floor" geom2="plate"/>
  </contact>

  <equality>
    <!-- closes the five-bar at the foot; anchor in lower1's frame -->
    <connect name="footloop" body1="lower1" body2="lower2" anchor="0 0 -0.3"
             solref="0.0004 1" solimp="0.99 0.999 0.0001"/>
    <!-- holds the body at a fixed height (spring-damper and force tests); off by default -->
    <joint name="body_lock" joint1="slider" polycoef="0 0 0 0 0" active="false"
           solref="0.0004 1" solimp="0.99 0.999 0.0001"/>
  </equality>

  <actuator>
    <!-- joint torques in N m; the drive model (not MuJoCo) enforces the current limits -->
    <motor name="m1" joint="phi1" gear="1"/>
    <motor name="m2" joint="phi2" gear="1"/>
  </actuator>
</mujoco>

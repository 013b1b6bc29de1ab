<!--
  The ktdsl kitchen: a table, a pedestal for the arm and the objects a task file names.

  How ktdsl reads this file (ktdsl/robot/world.py):
  - OBJECTS are the top-level bodies below that have a free joint. Their body names are the names the task
    language uses (`take(water)`, `cup.used`). Add a free body here and it becomes an object; nothing in the
    code lists them.
  - PARTICLES are not written here; world.py adds them before compiling, so counts and masses can change
    cleanly. `<numeric name="particles:NAME" data="count radius mass"/>` fills the object NAME: the spheres
    start on a grid inside its cylinder site `NAME_fill` and fall to its floor while the scene settles.
  - PLACEMENT: `<numeric name="place:NAME" data="xmin xmax ymin ymax yawmin yawmax"/>` (world frame, m and
    degrees) is the range NAME's origin is drawn from under the seed. Bodies welded to a placed object by an
    active weld (the cap) and its particles move with it. Objects without a range stay where they are.
  - The arm's base is attached at the site `robot_mount`; the arm faces +x, along the table.
  - `cup_inside` is the cup's inner volume (the judge of what landed in the cup); `spoon_tip` is the point
    that must move inside it when stirring; `NAME_grasp` is where a TCP closes on NAME: from above in the
    site's frame if its z axis points down, else from the side, approaching from the robot (ktdsl/robot/reach.py).

  Physics settings below were verified for pouring rigid particles (SPEC.md, section 5): contact solref
  "0.004 1" (twice the timestep; MuJoCo's 0.02 lets falling spheres sink through thin floors), condim 3,
  friction 0.5, margin 0, walls 4 mm, particle-particle contacts on. Collision bits keep particles cheap:
  bit 1 is ordinary solids, bit 4 is particles (bit 2 is the arm's own, see lwr4.xml); a geom with
  contype=conaffinity=5 (containers, table, floor, spoon) meets both, plain geoms (tea bag, the arm) never
  meet particles.

  Hollow shapes are rings of thin boxes (`replicate` copies one wall slab around the axis), because MuJoCo
  collides meshes as their convex hulls.
-->
<mujoco model="kitchen">
  <compiler angle="degree" autolimits="true"/>

  <option timestep="0.002" integrator="implicitfast" cone="elliptic" impratio="10">
    <!-- Bodies at rest sleep, so settled particles cost almost nothing until something touches them. -->
    <flag sleep="enable"/>
  </option>

  <visual>
    <global offwidth="1280" offheight="960"/>
    <quality shadowsize="0"/>
  </visual>

  <default>
    <geom solref="0.004 1" condim="3" friction="0.5 0.005 0.0001" margin="0"/>
    <!-- Solids that hold or stir particles. -->
    <default class="vessel">
      <geom contype="5" conaffinity="5"/>
    </default>
    <default class="solid">
      <geom contype="1" conaffinity="1"/>
    </default>
    <default class="decor">
      <geom contype="0" conaffinity="0"/>
    </default>
  </default>

  <asset>
    <texture name="sky" type="skybox" builtin="gradient" rgb1="0.75 0.82 0.90" rgb2="0.35 0.40 0.48" width="256" height="256"/>
    <texture name="grid" type="2d" builtin="checker" rgb1="0.82 0.82 0.80" rgb2="0.72 0.72 0.70" width="256" height="256"/>
    <material name="floor" texture="grid" texrepeat="8 8"/>
    <material name="wood" rgba="0.62 0.45 0.30 1"/>
    <material name="steel" rgba="0.55 0.57 0.60 1"/>
    <material name="ceramic" rgba="0.93 0.93 0.90 1"/>
    <material name="glass" rgba="0.55 0.75 0.90 0.45"/>
    <material name="cap" rgba="0.85 0.15 0.12 1"/>
    <material name="jar" rgba="0.45 0.30 0.20 0.55"/>
    <material name="tea" rgba="0.85 0.78 0.55 1"/>
  </asset>

  <custom>
    <!-- Water: 20 spheres of r = 5 mm, 3 g (about 23x real time with the solver alone). -->
    <numeric name="particles:water" data="20 0.005 0.003"/>
    <!-- Coffee powder: 40 grains of r = 3 mm, 0.2 g. -->
    <numeric name="particles:coffee" data="40 0.003 0.0002"/>
    <!-- Placement ranges: xmin xmax ymin ymax (m, world) yawmin yawmax (deg). The base is at the origin;
         origins are kept 0.50-0.80 m from it (ktdsl/robot/placement.py REACH): nearer, the folded elbow
         cannot bring a side grasp down to table height; farther, the arm is stretched out. -->
    <!-- Proximity spheres (segmentation, paper Sect. 4.1), about each object's origin at its base, are the
         task's proximity_radius unless given here. The paper says to choose r for the setup: a far-object
         motion is replayed as a straight line to where it entered a sphere, so a sphere must be entered
         where a straight approach is safe (above a bottle, not beside it), and things are poured into the
         cup from above with the hand 0.25-0.3 m from its base. -->
    <numeric name="proximity:cup" data="0.35"/>
    <!-- Goals taught at these objects are kept in their reach frame (at the object, x from the robot's base
         towards it) rather than in their own frame: how a round cup, bottle or jar happens to be turned means
         nothing, and the spoon turns in the hand while stirring, so its yaw when set down would swing the
         withdrawal taught after it. The tea bag keeps its own frame (the fingers close across it). -->
    <numeric name="reach_frame:cup" data="1"/>
    <numeric name="reach_frame:water" data="1"/>
    <numeric name="reach_frame:coffee" data="1"/>
    <numeric name="reach_frame:spoon" data="1"/>
    <numeric name="proximity:water" data="0.25"/>
    <numeric name="proximity:coffee" data="0.25"/>
    <numeric name="proximity:spoon" data="0.20"/>
    <!-- A loose cap lies in the person's far corner, where they set it down after uncapping: out of the arm's
         paths (near the table's front edge the jar's return swept it off the table). -->
    <numeric name="place:cap" data="0.90 0.98 0.42 0.52 0 360"/>
    <numeric name="place:cup" data="0.58 0.70 -0.10 0.10 0 360"/>
    <numeric name="place:water" data="0.50 0.68 0.16 0.34 0 360"/>
    <numeric name="place:coffee" data="0.50 0.68 -0.34 -0.16 0 360"/>
    <numeric name="place:spoon" data="0.70 0.78 -0.26 -0.06 -30 30"/>
    <numeric name="place:tea" data="0.62 0.70 0.08 0.28 -30 30"/>
  </custom>

  <worldbody>
    <light name="sun" pos="0.5 -0.6 2.5" dir="0 0.3 -1" directional="true" diffuse="0.7 0.7 0.7"/>
    <light name="fill" pos="-1 1 2" dir="0.5 -0.4 -1" diffuse="0.3 0.3 0.3"/>
    <!-- Looks at the table from the side so the arm, its pedestal and every object are in view. -->
    <camera name="overview" pos="0.5 -1.3 1.75" xyaxes="0.999 0.039 0 -0.022 0.568 0.822" fovy="55"/>
    <camera name="top" pos="0.95 0 2.0" xyaxes="0 -1 0 0.963 0 -0.27" fovy="50"/>

    <geom name="floor" type="plane" size="3 3 0.1" material="floor" class="vessel"/>

    <!-- Table: top surface at z = 0.75 m, x from 0.25 to 1.05 m, y from -0.6 to 0.6 m. -->
    <body name="table" pos="0.65 0 0">
      <geom name="table_top" type="box" size="0.4 0.6 0.02" pos="0 0 0.73" material="wood" class="vessel"/>
      <geom type="box" size="0.025 0.025 0.355" pos="0.35 0.55 0.355" material="wood" class="solid"/>
      <geom type="box" size="0.025 0.025 0.355" pos="0.35 -0.55 0.355" material="wood" class="solid"/>
      <geom type="box" size="0.025 0.025 0.355" pos="-0.35 0.55 0.355" material="wood" class="solid"/>
      <geom type="box" size="0.025 0.025 0.355" pos="-0.35 -0.55 0.355" material="wood" class="solid"/>
    </body>

    <!-- Pedestal beside the table edge; its top is level with the table top, the arm stands on it. -->
    <body name="pedestal" pos="0 0 0">
      <geom name="pedestal" type="box" size="0.11 0.11 0.375" pos="0 0 0.375" material="steel" class="solid"/>
      <site name="robot_mount" pos="0 0 0.75" size="0.01"/>
    </body>

    <!-- Cup: 40 mm inner radius, 4 mm walls, 8 mm floor, rim 0.10 m above its base. -->
    <body name="cup" pos="0.55 0 0.75">
      <freejoint name="cup"/>
      <inertial pos="0 0 0.04" mass="0.2" diaginertia="0.00055 0.00055 0.00039"/>
      <geom name="cup_floor" type="cylinder" size="0.044 0.004" pos="0 0 0.004" material="ceramic" class="vessel"/>
      <replicate count="16" euler="0 0 22.5">
        <geom name="cup_wall" type="box" size="0.002 0.009 0.046" pos="0.042 0 0.054" material="ceramic" class="vessel"/>
      </replicate>
      <site name="cup_inside" type="cylinder" size="0.04 0.046" pos="0 0 0.054" rgba="0 0 0 0"/>
      <site name="cup_grasp" pos="0 0 0.08" size="0.005" rgba="0 0 0 0"/>
    </body>

    <!-- Water bottle: 30 mm inner radius, 4 mm walls, a shoulder 18 deg off the axis narrowing to a 15 mm neck
         (particles slide out once the bottle is tilted past about 110 deg), mouth 0.21 m above the base.
         0.24 kg of plastic + 60 g of water = 0.3 kg. -->
    <body name="water" pos="0.5 0.25 0.75">
      <freejoint name="water"/>
      <inertial pos="0 0 0.09" mass="0.24" diaginertia="0.00102 0.00102 0.00028"/>
      <geom name="water_floor" type="cylinder" size="0.034 0.004" pos="0 0 0.004" material="glass" class="vessel"/>
      <replicate count="16" euler="0 0 22.5">
        <geom name="water_wall" type="box" size="0.002 0.007 0.062" pos="0.032 0 0.069" material="glass" class="vessel"/>
      </replicate>
      <replicate count="16" euler="0 0 22.5">
        <geom name="water_shoulder" type="box" size="0.002 0.007 0.026" pos="0.0245 0 0.1531" euler="0 -18 0"
              material="glass" class="vessel"/>
      </replicate>
      <replicate count="12" euler="0 0 30">
        <geom name="water_neck" type="box" size="0.002 0.0052 0.018" pos="0.017 0 0.192" material="glass" class="vessel"/>
      </replicate>
      <site name="water_fill" type="cylinder" size="0.024 0.05" pos="0 0 0.058" rgba="0 0 0 0"/>
      <site name="water_mouth" pos="0 0 0.21" size="0.005" rgba="0 0 0 0"/>
      <site name="water_grasp" pos="0 0 0.10" size="0.005" rgba="0 0 0 0"/>
    </body>

    <!-- Cap: a disk that fits the neck. The kitchen starts with the bottle open and the cap lying on the table
         (its `place:cap` range); `build_world(..., welds={"cap_on": True})` starts it screwed on, written here
         at its place on the neck (the weld `cap_on` below). Removing it = switch the weld off and move it away. -->
    <body name="cap" pos="0.5 0.25 0.966">
      <freejoint name="cap"/>
      <geom name="cap" type="cylinder" size="0.021 0.006" mass="0.01" material="cap" class="vessel"/>
    </body>

    <!-- Coffee jar: open, 34 mm inner radius, 4 mm walls, 0.09 m tall. -->
    <body name="coffee" pos="0.5 -0.25 0.75">
      <freejoint name="coffee"/>
      <inertial pos="0 0 0.04" mass="0.15" diaginertia="0.00030 0.00030 0.00019"/>
      <geom name="coffee_floor" type="cylinder" size="0.038 0.004" pos="0 0 0.004" material="jar" class="vessel"/>
      <replicate count="16" euler="0 0 22.5">
        <geom name="coffee_wall" type="box" size="0.002 0.0078 0.041" pos="0.036 0 0.049" material="jar" class="vessel"/>
      </replicate>
      <site name="coffee_fill" type="cylinder" size="0.029 0.03" pos="0 0 0.04" rgba="0 0 0 0"/>
      <site name="coffee_mouth" pos="0 0 0.09" size="0.005" rgba="0 0 0 0"/>
      <site name="coffee_grasp" pos="0 0 0.075" size="0.005" rgba="0 0 0 0"/>
    </body>

    <!-- Spoon, lying on its bowl and the knob at the handle's end; the handle axis is 16 mm above the table
         so the finger pads (which reach 25 mm past the TCP) close around it without hitting the table.
         It meets particles, so stirring moves them. The knob and the bowl are round, so laid down with a
         little roll the spoon rocks about its handle; with condim 3 nothing resists rolling and it rocked
         at ±46° for as long as a run went on (a coin toss for the 45° "knocked over" judge). condim 6 adds
         the default torsional and rolling friction, and the rocking dies out within about 2 s. -->
    <body name="spoon" pos="0.64 -0.17 0.766">
      <freejoint name="spoon"/>
      <geom name="spoon_handle" type="capsule" fromto="-0.075 0 0 0.065 0 0" size="0.006" mass="0.03"
            material="steel" class="vessel"/>
      <geom name="spoon_knob" type="sphere" size="0.016" pos="-0.078 0 0" mass="0.01" material="steel" class="vessel"
            condim="6"/>
      <geom name="spoon_bowl" type="ellipsoid" size="0.022 0.016 0.01" pos="0.085 0 -0.006" mass="0.01" condim="6"
            material="steel" class="vessel"/>
      <site name="spoon_tip" pos="0.105 0 -0.006" size="0.004" rgba="0 0 0 0"/>
      <!-- From above, fingers across the handle, TCP 12 mm over its axis so the fingertips clear the table. -->
      <site name="spoon_grasp" pos="-0.03 0 0.012" xyaxes="0 1 0 1 0 0" size="0.005" rgba="0 0 0 0"/>
    </body>

    <!-- Tea bag: a plump 5 x 4 x 2.4 cm pillow (thick enough for the pads), its tag string drawn on top. -->
    <body name="tea" pos="0.64 0.17 0.762">
      <freejoint name="tea"/>
      <geom name="tea_bag" type="box" size="0.025 0.02 0.012" mass="0.01" material="tea" class="solid"/>
      <geom name="tea_string" type="capsule" fromto="0.025 0 0.01 0.06 0 0.01" size="0.0008" material="tea" class="decor"/>
      <geom name="tea_tag" type="box" size="0.008 0.006 0.001" pos="0.066 0 0.01" rgba="0.8 0.2 0.2 1" class="decor"/>
      <site name="tea_grasp" pos="0 0 0.016" xyaxes="0 1 0 1 0 0" size="0.005" rgba="0 0 0 0"/>
    </body>
  </worldbody>

  <equality>
    <!-- The cap on the bottle: off at the start unless a run asks for a closed bottle. -->
    <weld name="cap_on" body1="water" body2="cap" active="false"/>
  </equality>

  <contact>
    <exclude body1="water" body2="cap"/>
  </contact>
</mujoco>

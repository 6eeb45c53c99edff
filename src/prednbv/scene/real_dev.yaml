# The real-dev suite: real meshes from the pinned robosuite (MIT) and dm-control (Apache-2.0) wheels.
# For development and evaluation only: never train on them. See docs/real_dev.md and prednbv.scene.real_dev.
#
# name: unique id. kind: what it is. source: the wheel, package==version. files: paths inside the wheel, merged;
# an MJCF (.xml) stands for its visual mesh geoms posed at `joints` (radians; others 0). licence: the wheel's
# licence. up: the files' axis that points up (checked by eye in docs/real_dev.png). size: largest side, metres.
meshes:
  # ---------------------------------------------------------------- robosuite==1.5.2 (MIT)
  - name: spot
    kind: legged robot
    source: robosuite==1.5.2
    files: [robosuite/models/assets/robots/spot/robot.xml]
    joints: {fl_hy_leg_joint: 0.8, fr_hy_leg_joint: 0.8, hl_hy_leg_joint: 0.8, hr_hy_leg_joint: 0.8,
             fl_kn_leg_joint: -1.6, fr_kn_leg_joint: -1.6, hl_kn_leg_joint: -1.6, hr_kn_leg_joint: -1.6}
    licence: MIT
    up: z
    size: 10
  - name: gr1_humanoid
    kind: humanoid robot
    source: robosuite==1.5.2
    files: [robosuite/models/assets/robots/gr1/robot.xml]
    licence: MIT
    up: z
    size: 25
  - name: tiago
    kind: mobile manipulator
    source: robosuite==1.5.2
    files: [robosuite/models/assets/robots/tiago/robot.xml]
    licence: MIT
    up: z
    size: 12
  - name: baxter
    kind: two-arm robot
    source: robosuite==1.5.2
    files: [robosuite/models/assets/robots/baxter/robot.xml]
    joints: {right_s0: 0.403, right_s1: -0.636, right_e0: 0.114, right_e1: 1.432, right_w0: 0.735, right_w1: 1.205,
             right_w2: -0.269, left_s0: -0.403, left_s1: -0.636, left_e0: -0.114, left_e1: 1.432, left_w0: -0.735,
             left_w1: 1.205, left_w2: 0.269}
    licence: MIT
    up: z
    size: 12
  - name: panda_arm
    kind: robot arm
    source: robosuite==1.5.2
    files: [robosuite/models/assets/robots/panda/robot.xml]
    joints: {joint2: 0.19635, joint4: -2.61799, joint6: 2.94159, joint7: 0.785398}
    licence: MIT
    up: z
    size: 15
  - name: sawyer_arm
    kind: robot arm
    source: robosuite==1.5.2
    files: [robosuite/models/assets/robots/sawyer/robot.xml]
    joints: {right_j1: -1.18, right_j3: 2.18, right_j5: 0.57, right_j6: -1.57}
    licence: MIT
    up: z
    size: 15
  - name: omron_base
    kind: mobile base
    source: robosuite==1.5.2
    files: [robosuite/models/assets/bases/omron_mobile_base.xml]
    licence: MIT
    up: z
    size: 8
  - name: rethink_pedestal
    kind: pedestal
    source: robosuite==1.5.2
    files: [robosuite/models/assets/bases/meshes/rethink_mount/pedestal.stl]
    licence: MIT
    up: z
    size: 10
  - name: bottle
    kind: bottle
    source: robosuite==1.5.2
    files: [robosuite/models/assets/objects/meshes/bottle.stl]
    licence: MIT
    up: z
    size: 20
  - name: can
    kind: can
    source: robosuite==1.5.2
    files: [robosuite/models/assets/objects/meshes/can.stl]
    licence: MIT
    up: z
    size: 14
  - name: milk_carton
    kind: carton
    source: robosuite==1.5.2
    files: [robosuite/models/assets/objects/meshes/milk.stl]
    licence: MIT
    up: z
    size: 18
  - name: cereal_box
    kind: box
    source: robosuite==1.5.2
    files: [robosuite/models/assets/objects/meshes/cereal.stl]
    licence: MIT
    up: z
    size: 30
  - name: bread
    kind: loaf
    source: robosuite==1.5.2
    files: [robosuite/models/assets/objects/meshes/bread.stl]
    licence: MIT
    up: z
    size: 6
  - name: lemon
    kind: fruit
    source: robosuite==1.5.2
    files: [robosuite/models/assets/objects/meshes/lemon.stl]
    licence: MIT
    up: z
    size: 4
  # ---------------------------------------------------------------- dm-control==1.0.53 (Apache-2.0)
  - name: dog
    kind: animal
    source: dm-control==1.0.53
    files: [dm_control/suite/dog_assets/SKINbody.stl]
    licence: Apache-2.0
    up: z
    size: 12
  - name: rat
    kind: animal
    source: dm-control==1.0.53
    files: [dm_control/locomotion/walkers/assets/rodent_walker_skin.skn]
    licence: Apache-2.0
    up: z
    size: 8
  - name: fruitfly
    kind: insect
    source: dm-control==1.0.53
    files: [dm_control/locomotion/walkers/assets/fruitfly_v2/fruitfly.xml]
    licence: Apache-2.0
    up: z
    size: 14
  - name: dog_skull
    kind: skull
    source: dm-control==1.0.53
    files: [dm_control/suite/dog_assets/BONEMergedSkull.stl]
    licence: Apache-2.0
    up: z
    size: 6
  - name: dog_pelvis
    kind: bone
    source: dm-control==1.0.53
    files: [dm_control/suite/dog_assets/BONEPelvis.stl]
    licence: Apache-2.0
    up: z
    size: 8
  - name: jaco_arm
    kind: robot arm
    source: dm-control==1.0.53
    files: [dm_control/third_party/kinova/jaco_arm.xml]
    joints: {joint_2: 2.6, joint_3: 4.5, joint_4: 1.0, joint_5: 1.0}
    licence: Apache-2.0
    up: z
    size: 15

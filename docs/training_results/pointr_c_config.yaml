model: pointr_c_small
init_checkpoint: runs/pointr_small/ckpt-last.pth
dataset: pcn
data_root: data/procedural
shapenet_pc_path: ''
val_split: val
partial_dirs:
- partial
- partial_lidar
classes: []
n_points: 2048
complete_points: 16384
sampling: upsample
mirror_axes:
- 0
- 1
num_workers: 0
input_frame: partial
curriculum: true
stages:
- - 25.0
  - 0.0
- - 25.0
  - 0.1
- - 45.0
  - 0.1
- - 45.0
  - 0.25
- - 45.0
  - 0.5
- - 90.0
  - 0.5
- - 180.0
  - 0.5
- - 360.0
  - 0.5
stage_steps: 60
steps: 4500
batch_size: 8
lr: 0.0002
weight_decay: 0.0005
lr_decay: 0.9
decay_epochs: 21.0
lr_floor: 0.02
bn_momentum: 0.02
bn_floor: 0.01
steps_per_epoch: 0
grad_clip: 10.0
loss_gt_points: 4096
val_every: 100
val_samples: 16
val_batch: 8
ckpt_every: 10
log_every: 1
out_dir: runs/pointr_c_small
time_limit_minutes: 170
seed: 0
num_threads: 1
progress: true

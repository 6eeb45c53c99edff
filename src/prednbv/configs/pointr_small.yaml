# pointr_small: the same PoinTr architecture (DGCNN grouper, 6 encoder / 8 decoder geometry-aware blocks, 6 heads,
# folding head), narrower (trans_dim 192) with 64 queries and fold_step 8 -> 4096 + 2048 fine points.
# Sized to train on a 2-core CPU. Optimiser and schedules are the official recipe; the dataset section is the
# ShapeNet-55 format (complete clouds of 8192 points, partials cut on the fly) -- training code may override it.
optimizer:
  type: AdamW
  kwargs:
    lr: 0.0005
    weight_decay: 0.0005

scheduler:
  type: LambdaLR
  kwargs:
    decay_step: 21
    lr_decay: 0.76
    lowest_decay: 0.02

bnmscheduler:
  type: Lambda
  kwargs:
    decay_step: 21
    bn_decay: 0.5
    bn_momentum: 0.9
    lowest_decay: 0.01

dataset:
  train:
    _base_: &small
      NAME: ShapeNet
      DATA_PATH: data/ShapeNet55-34/ShapeNet-55
      N_POINTS: 8192
      PC_PATH: data/ShapeNet55-34/shapenet_pc
    others: {subset: train}
  val:
    _base_: *small
    others: {subset: test}
  test:
    _base_: *small
    others: {subset: test}

model:
  NAME: PoinTr
  num_pred: 4096
  num_query: 64
  knn_layer: 1
  trans_dim: 192

total_bs: 8
step_per_update: 1
max_epoch: 100

consider_metric: CDL1

# PoinTr on ShapeNet-55: the official cfgs/ShapeNet55_models/PoinTr.yaml layout and values.
# Dataset values from cfgs/dataset_configs/ShapeNet-55.yaml, written inline (the official file uses `_base_` paths).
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
    _base_: &shapenet55
      NAME: ShapeNet
      DATA_PATH: data/ShapeNet55-34/ShapeNet-55
      N_POINTS: 8192
      PC_PATH: data/ShapeNet55-34/shapenet_pc
    others: {subset: train}
  val:
    _base_: *shapenet55
    others: {subset: test}
  test:
    _base_: *shapenet55
    others: {subset: test}

model:
  NAME: PoinTr
  num_pred: 6144
  num_query: 96
  knn_layer: 1
  trans_dim: 384

total_bs: 96
step_per_update: 1
max_epoch: 200

consider_metric: CDL2

# PoinTr on PCN: the official cfgs/PCN_models/PoinTr.yaml layout and values.
# The official file pulls each dataset split from cfgs/dataset_configs/PCN.yaml via `_base_`; here the merged
# values are written inline, so the file is self-contained.
optimizer:
  type: AdamW
  kwargs:
    lr: 0.0005
    weight_decay: 0.0005

scheduler:
  type: LambdaLR
  kwargs:
    decay_step: 21
    lr_decay: 0.9
    lowest_decay: 0.02   # lr factor = max(lr_decay ** (epoch / decay_step), lowest_decay)

bnmscheduler:
  type: Lambda
  kwargs:
    decay_step: 21
    bn_decay: 0.5
    bn_momentum: 0.9
    lowest_decay: 0.01   # momentum = max(bn_momentum * bn_decay ** (epoch / decay_step), lowest_decay)

dataset:
  train:
    _base_: &pcn
      NAME: PCN
      CATEGORY_FILE_PATH: data/PCN/PCN.json
      N_POINTS: 16384
      N_RENDERINGS: 8
      CARS: false
      PARTIAL_POINTS_PATH: data/PCN/%s/partial/%s/%s/%02d.pcd
      COMPLETE_POINTS_PATH: data/PCN/%s/complete/%s/%s.pcd
    others: {subset: train}
  val:
    _base_: *pcn
    others: {subset: test}
  test:
    _base_: *pcn
    others: {subset: test}

model:
  NAME: PoinTr
  num_pred: 14336
  num_query: 224
  knn_layer: 1
  trans_dim: 384

total_bs: 48
step_per_update: 1
max_epoch: 300

consider_metric: CDL1

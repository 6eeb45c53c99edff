model:
  NAME: PoinTr
  num_pred: 4096
  num_query: 64
  knn_layer: 1
  trans_dim: 96
input:
  frame: partial
  n_points: 2048
  sampling: upsample
  normalisation: centroid and max radius of the input cloud (unit sphere)
training:
  steps: 3131
  curriculum: true
  source: runs/pointr_c_small/ckpt-last.pth
  val_metrics_perturbed:
    F-Score: 0.20048625394701958
    CDL1: 38.55969081632793
    CDL2: 6.569962948560715

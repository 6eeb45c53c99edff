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
  steps: 730
  curriculum: true
  source: runs/pointr_c_small/ckpt-last.pth
  val_metrics_perturbed:
    F-Score: 0.15789429703727365
    CDL1: 64.17055707424879
    CDL2: 21.258293782011606

#!/usr/bin/env bash
# Reproduce the shipped PoinTr-C end to end: data -> PoinTr -> PoinTr-C curriculum -> Table I -> fp16 export.
#
#   scripts/train_pointr_c.sh            # every stage, in order (each stage resumes if interrupted)
#   scripts/train_pointr_c.sh eval       # one stage: data | base | curriculum | eval | export
#
# The shipped run used 2 shared CPU cores (no GPU, load 4-8 from other jobs): 2 DDP processes (gloo) x 1 thread,
# which on a busy machine is several times faster than 1 process x 2 threads. Each stage ran on a wall-time
# budget; BASE_STEPS and CURRICULUM_STEPS are the step counts they reached, so this script repeats the run by steps
# (the first ~75 base steps ran as 1 process x 2 threads before the switch; the data order then changed with the
# number of processes, so a rerun matches the shipped run in recipe and length, not bit for bit). The curriculum
# stage ran in three sittings (730 steps, then resumed twice with --resume and a larger --steps; stopped by SIGTERM
# at 3131, which writes a final complete checkpoint).
# Checkpoints go to runs/ every 10 steps (ckpt-last.pth, atomic), so `--resume` continues an interrupted stage.
set -euo pipefail
cd "$(dirname "$0")/.."

PY=${PY:-.venv/bin/python}
PREDNBV=${PREDNBV:-.venv/bin/prednbv}
TORCHRUN=${TORCHRUN:-.venv/bin/torchrun --standalone --nproc_per_node 2 -m prednbv.cli}
export OMP_NUM_THREADS=1
NICE=${NICE:-nice -n 10}
DATA=${DATA:-data/procedural}
BASE_OUT=${BASE_OUT:-runs/pointr_small}
C_OUT=${C_OUT:-runs/pointr_c_small}
BASE_STEPS=${BASE_STEPS:-879}
CURRICULUM_STEPS=${CURRICULUM_STEPS:-3131}
EVAL_OUT=${EVAL_OUT:-runs/evaluation}
EVAL_PER_CLASS=${EVAL_PER_CLASS:-12}
SHIP=${SHIP:-src/prednbv/checkpoints/pointr_c_small.pth}

data() {  # 8 classes x 250 objects (200 train / 25 val / 25 test), 8 camera (160x120) + 8 LiDAR partials each
  $NICE $PREDNBV train --make-data "$DATA" --objects-per-class 250 --camera-views 8 --lidar-views 8 --data-seed 0 \
    --classes airplane rocket tower train watercraft bridge building wind_turbine --families classic
}

base() {  # PoinTr (pointr_c_small variant, C=96), unperturbed, canonical frame, official recipe
  $NICE $TORCHRUN train --config pointr_small_procedural --data "$DATA" --out "$BASE_OUT" --steps "$BASE_STEPS" --resume
}

curriculum() {  # PoinTr-C: fine-tune from PoinTr through the paper's 8 stages (60 steps each, then the last holds)
               # (--set time_limit_minutes=170: the preset stops each sitting after 30 min)
  $NICE $TORCHRUN train --config pointr_c_small_procedural --data "$DATA" --out "$C_OUT" --steps "$CURRICULUM_STEPS" \
    --init "$BASE_OUT/ckpt-last.pth" --resume --set time_limit_minutes=170
}

eval() {  # Table I on the held-out test objects, depth camera and LiDAR, without and with perturbation;
          # PoinTr twice: as trained (canonical frame) and fed like PoinTr-C (own centroid and radius, as Pred-NBV runs it)
  $NICE $PREDNBV evaluate --checkpoint "$BASE_OUT/ckpt-last.pth" --checkpoint "$BASE_OUT/ckpt-last.pth" \
    --checkpoint "$C_OUT/ckpt-last.pth" --label PoinTr --label "PoinTr (own-centroid input)" --label PoinTr-C \
    --frame model --frame partial --frame model --data "$DATA" --max-per-class "$EVAL_PER_CLASS" \
    --processes 2 --threads 1 -o "$EVAL_OUT"
}

export_ckpt() {  # fp16 official-format checkpoint + YAML (model keys and input recipe) for the completer
  $PY -m prednbv.training.export "$C_OUT/ckpt-last.pth" "$SHIP"
}

case "${1:-all}" in
  data) data ;;
  base) base ;;
  curriculum) curriculum ;;
  eval) eval ;;
  export) export_ckpt ;;
  all) data; base; curriculum; eval; export_ckpt ;;
  *) echo "usage: $0 [all|data|base|curriculum|eval|export]" >&2; exit 2 ;;
esac

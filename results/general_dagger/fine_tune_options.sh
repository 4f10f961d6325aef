# Sourced by the fine-tunes of the shipped general policy (sessions 12 and 13: run_s12.sh here,
# ../general_dagger_nodemo/run_s13.sh and run_weak_s13.sh): the general run's options
# (src/sonobot/pretrained/general/README.md) with the fine-tune's rounds and fit learning rate,
# and the general run's six env variants.
FINE_TUNE_OPTIONS="--pipeline ours --init-from general --steps 0 --envs 6 --dagger-rounds 8 --dagger-episodes 40 \
--bc-learning-rate 3e-4 --log-std-init -1.6 --learning-rate 1e-4 --target-kl 0.015 --phantom any --history 1 \
--expert-boost proportional --expert-press-force 15 --expert-max-boost 0 --expert-recover-force 4 \
--expert-yaw-blind unseen --expert-sweep-mm 5"
GENERAL_VARIANTS="--env-variant motion=static --env-variant motion=static,interference=occlusion \
--env-variant motion=moving --env-variant motion=moving,interference=occlusion \
--env-variant phantom=phantom3,motion=static,interference=occlusion \
--env-variant phantom=phantom3,motion=moving,interference=occlusion"

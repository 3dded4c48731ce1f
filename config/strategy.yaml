# Walking strategy the lipm_model node runs (ROS parameter 'strategy', nao_walk.strategies):
#   lipm             closed-loop 3D-LIPM (thesis 8.2)
#   lipm_alternative 3D-LIPM with the thesis 8.4 x update (walk.yaml lipm_model.alternative_*)
#   preview          cart-table ZMP preview control (thesis 5.3.1; config/preview.yaml; run the
#                    walking_engine with preview.yaml walk_overrides, gait.speed_control false)
#   open_loop        3D-LIPM without measurement feedback
strategy: lipm

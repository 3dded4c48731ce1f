"""Cart-table ZMP preview control (thesis 5.3.1, Kajita et al. 2003): a ROS-free numpy core.

- :mod:`.cart_table` -- the cart-table model (eq. 5.1-5.3) and the ZMP of a CoM trajectory;
- :mod:`.preview_gains` -- :class:`PreviewParams` and the preview gains from the discrete algebraic
  Riccati equation (eq. 5.4/5.5);
- :mod:`.zmp_reference` -- ZMP reference trajectories from planned footsteps (Fig. 5.7);
- :mod:`.preview_servo` -- the preview servo that drives the cart-table model (Fig. 5.8).
"""
from nao_walk.preview.cart_table import CartTable, zmp_of_trajectory
from nao_walk.preview.preview_servo import PreviewController, track_reference
from nao_walk.preview.preview_gains import PreviewGains, PreviewParams, preview_gains
from nao_walk.preview.zmp_reference import ZmpPlan, footstep_plan, sample_reference

__all__ = ['CartTable', 'zmp_of_trajectory', 'PreviewController', 'track_reference',
           'PreviewGains', 'PreviewParams', 'preview_gains', 'ZmpPlan', 'footstep_plan',
           'sample_reference']

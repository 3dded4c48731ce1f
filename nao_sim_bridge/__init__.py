"""nao_sim_bridge: DCM-style command engine and the MuJoCo NAO behind it.

Modules (numpy/MuJoCo cores first, the ROS node last):

* ``dcm_engine``  -- timed-command interpolation with the four DCM combination modes;
* ``sim_config``  -- :class:`SimConfig`, all simulation parameters (``config/sim.yaml``);
* ``sim_model``   -- the MjSpec/MjModel built from ``urdf/`` + floor, servos, IMU sites;
* ``dead_time``   -- the command dead-time FIFO;
* ``sensors``     -- NAO sensor error models, FSR cell distribution;
* ``ground_truth``-- torso pose/twist, CoM, CoP/ZMP from contact forces, fallen flag;
* ``sim_robot``   -- :class:`SimRobot`: one DCM cycle per ``step()`` (the core loop);
* ``render``      -- headless PNG/mp4 rendering;
* ``ros_convert`` -- ROS message <-> core translation;
* ``bridge_node`` -- the ``sim_bridge`` ROS 2 node.

Real-robot bridges (same topics as sim_bridge) and their fakes over the MuJoCo NAO:

* ``safety``      -- stiffness supervisor: ramps, controller watchdog, fall stop (numpy);
* ``robot_core``  -- DCM engine + joint limits + safety of a real-robot bridge (numpy);
* ``robot_node``  -- the ROS side shared by ``lola_bridge`` and ``naoqi_bridge``;
* ``fake_robot``  -- SimRobot read like firmware, ground truth publisher of the fakes;
* ``lola``        -- NAO V6: ``protocol`` (facts + codec), ``link`` (socket), ``bridge_node``
  (``lola_bridge``), ``fake`` (``fake_lola``);
* ``naoqi``       -- NAO V3.3..V5: ``protocol`` (DCM/ALMemory facts), ``bridge_node``
  (``naoqi_bridge``), ``fake`` (``fake_naoqi``).
"""

within GluonRobot;
model Arm "Rigid six-joint arm with geared drives: (M(q) + N^2 J_m) qdd = tau - h(q, qd) - friction"
  extends GluonRobot.Gluon6L3Data;
  parameter Real carried(unit = "kg", min = 0) = 0 "payload at the tool centre";
  input Real tau[6](each unit = "N.m") "joint-side drive torques";
  output Real payload_torque[6](each unit = "N.m") "the payload's share of each motor's torque (motor side)";
  Real q[6](each unit = "rad") "joint angles";
  Real qd[6](each unit = "rad/s") "joint speeds";
  Real qdd[6](each unit = "rad/s2") "joint accelerations";
  Real M[6, 6](each unit = "kg.m2") "mass matrix of the rigid links";
  Real friction[6](each unit = "N.m") "viscous and smooth Coulomb friction, joint side";
  Real specific_force[6](each unit = "m/s2") "rigid-body specific force at each sensor along its axis";
  GluonRobot.NewtonEuler bias(payload = carried) "Coriolis, centrifugal and gravity torques h(q, qd)";
  GluonRobot.NewtonEuler col1(payload = carried) "column 1 of M(q)";
  GluonRobot.NewtonEuler col2(payload = carried) "column 2 of M(q)";
  GluonRobot.NewtonEuler col3(payload = carried) "column 3 of M(q)";
  GluonRobot.NewtonEuler col4(payload = carried) "column 4 of M(q)";
  GluonRobot.NewtonEuler col5(payload = carried) "column 5 of M(q)";
  GluonRobot.NewtonEuler col6(payload = carried) "column 6 of M(q)";
  GluonRobot.NewtonEuler motion(payload = carried) "the actual motion, for the accelerations at the sensors";
  GluonRobot.NewtonEuler bare "the actual motion without the payload, for its share of the torques";
equation
  der(q) = qd;
  der(qd) = qdd;
  bias.q = q;
  bias.qd = qd;
  bias.qdd = fill(0.0, 6);
  bias.g = gravity;
  col1.q = q;
  col1.qd = fill(0.0, 6);
  col1.qdd = {1, 0, 0, 0, 0, 0};
  col1.g = fill(0.0, 3);
  col2.q = q;
  col2.qd = fill(0.0, 6);
  col2.qdd = {0, 1, 0, 0, 0, 0};
  col2.g = fill(0.0, 3);
  col3.q = q;
  col3.qd = fill(0.0, 6);
  col3.qdd = {0, 0, 1, 0, 0, 0};
  col3.g = fill(0.0, 3);
  col4.q = q;
  col4.qd = fill(0.0, 6);
  col4.qdd = {0, 0, 0, 1, 0, 0};
  col4.g = fill(0.0, 3);
  col5.q = q;
  col5.qd = fill(0.0, 6);
  col5.qdd = {0, 0, 0, 0, 1, 0};
  col5.g = fill(0.0, 3);
  col6.q = q;
  col6.qd = fill(0.0, 6);
  col6.qdd = {0, 0, 0, 0, 0, 1};
  col6.g = fill(0.0, 3);
  motion.q = q;
  motion.qd = qd;
  motion.qdd = qdd;
  motion.g = gravity;
  bare.q = q;
  bare.qd = qd;
  bare.qdd = qdd;
  bare.g = gravity;
  for i in 1:6 loop
    payload_torque[i] = (motion.tau[i] - bare.tau[i]) / gear_ratio[i];
    M[i, 1] = col1.tau[i];
    M[i, 2] = col2.tau[i];
    M[i, 3] = col3.tau[i];
    M[i, 4] = col4.tau[i];
    M[i, 5] = col5.tau[i];
    M[i, 6] = col6.tau[i];
    friction[i] = viscous_friction[i] * qd[i] + coulomb_friction[i] * tanh(qd[i] / friction_speed[i]);
    // sensor j sits on frame j-1 (array index j): a + e x p + w x (w x p), along the axis
    specific_force[i] = sensor_ex[i] * (motion.ax[i] + motion.ey[i] * sensor_pz[i] - motion.ez[i] * sensor_py[i] + motion.wx[i] * (motion.wx[i] * sensor_px[i] + motion.wy[i] * sensor_py[i] + motion.wz[i] * sensor_pz[i]) - sensor_px[i] * (motion.wx[i] ^ 2 + motion.wy[i] ^ 2 + motion.wz[i] ^ 2))
      + sensor_ey[i] * (motion.ay[i] + motion.ez[i] * sensor_px[i] - motion.ex[i] * sensor_pz[i] + motion.wy[i] * (motion.wx[i] * sensor_px[i] + motion.wy[i] * sensor_py[i] + motion.wz[i] * sensor_pz[i]) - sensor_py[i] * (motion.wx[i] ^ 2 + motion.wy[i] ^ 2 + motion.wz[i] ^ 2))
      + sensor_ez[i] * (motion.az[i] + motion.ex[i] * sensor_py[i] - motion.ey[i] * sensor_px[i] + motion.wz[i] * (motion.wx[i] * sensor_px[i] + motion.wy[i] * sensor_py[i] + motion.wz[i] * sensor_pz[i]) - sensor_pz[i] * (motion.wx[i] ^ 2 + motion.wy[i] ^ 2 + motion.wz[i] ^ 2));
  end for;
  (M + reflected_inertia) * qdd = tau - bias.tau - friction;
  annotation(Documentation(info="<html><p>M(q) is built column by column from Newton-Euler
evaluations with unit accelerations and no velocity or gravity; h(q, qd) from one evaluation with
qdd = 0. <code>reflected_inertia</code> is diag(N<sup>2</sup> J<sub>m</sub>), the motor rotors
seen through the gears. A further evaluation with the actual qdd gives each frame's acceleration,
from which the specific force at each accelerometer follows, and, less one without the payload
(<code>carried</code>, a point mass at the tool centre), the payload's share of the torques.</p></html>"));
end Arm;

within GluonRobot;
model HousingChain "Radial vibration of the six motor housings, each coupled to its neighbours"
  parameter Real mass[6](each unit = "kg", each min = 1e-3) = {0.8, 0.6, 0.45, 0.35, 0.3, 0.2} "vibrating mass of each housing";
  parameter Real f1[6](each unit = "Hz", each min = 1) = {1800, 2000, 2300, 2600, 2900, 3200} "first radial mode of each housing";
  parameter Real f2_ratio(unit = "1", min = 1) = 1.2 "second radial mode / first";
  parameter Real axis_angle(unit = "rad") = 0.5236 "angle of the first mode's axis from the sensor (Y) axis";
  parameter Real zeta(unit = "1", min = 0, max = 1) = 0.03 "damping ratio of the housing modes";
  parameter Real coupling(unit = "1", min = 0) = 0.15 "stiffness to each neighbour / own first-mode stiffness";
  input Real Fy[6](each unit = "N") "radial force along Y";
  input Real Fz[6](each unit = "N") "radial force along Z";
  output Real acc_y[6](each unit = "m/s2") "housing acceleration along Y, the sensor axis";
  Real y[6](each unit = "m", each start = 0) "displacement along Y";
  Real z[6](each unit = "m", each start = 0) "displacement along Z";
  Real vy[6](each unit = "m/s", each start = 0) "velocity along Y";
  Real vz[6](each unit = "m/s", each start = 0) "velocity along Z";
  Real k1[6](each unit = "N/m") "first-mode stiffness";
  Real k2[6](each unit = "N/m") "second-mode stiffness";
  Real kyy[6](each unit = "N/m") "stiffness matrix, YY";
  Real kzz[6](each unit = "N/m") "stiffness matrix, ZZ";
  Real kyz[6](each unit = "N/m") "stiffness matrix, YZ";
  Real c[6](each unit = "N.s/m") "damping coefficient";
  Real kc[6](each unit = "N/m") "coupling stiffness to the previous housing (kc[1] unused)";
  Real ey[6](each unit = "N") "elastic force from the neighbours, Y";
  Real ez[6](each unit = "N") "elastic force from the neighbours, Z";
equation
  for j in 1:6 loop
    k1[j] = mass[j] * (2 * 3.141592653589793 * f1[j]) ^ 2;
    k2[j] = k1[j] * f2_ratio ^ 2;
    kyy[j] = k1[j] * cos(axis_angle) ^ 2 + k2[j] * sin(axis_angle) ^ 2;
    kzz[j] = k1[j] * sin(axis_angle) ^ 2 + k2[j] * cos(axis_angle) ^ 2;
    kyz[j] = (k1[j] - k2[j]) * cos(axis_angle) * sin(axis_angle);
    c[j] = 2 * zeta * sqrt(mass[j] * sqrt(k1[j] * k2[j]));
    kc[j] = coupling * k1[j];
    der(y[j]) = vy[j];
    der(z[j]) = vz[j];
    mass[j] * der(vy[j]) = Fy[j] - kyy[j] * y[j] - kyz[j] * z[j] - c[j] * vy[j] + ey[j];
    mass[j] * der(vz[j]) = Fz[j] - kyz[j] * y[j] - kzz[j] * z[j] - c[j] * vz[j] + ez[j];
    acc_y[j] = der(vy[j]);
  end for;
  ey[1] = kc[2] * (y[2] - y[1]);
  ez[1] = kc[2] * (z[2] - z[1]);
  for j in 2:5 loop
    ey[j] = kc[j] * (y[j - 1] - y[j]) + kc[j + 1] * (y[j + 1] - y[j]);
    ez[j] = kc[j] * (z[j - 1] - z[j]) + kc[j + 1] * (z[j + 1] - z[j]);
  end for;
  ey[6] = kc[6] * (y[5] - y[6]);
  ez[6] = kc[6] * (z[5] - z[6]);
  annotation(Documentation(info="<html><p>Each housing is a two-degree-of-freedom oscillator in its
radial plane (Y along the accelerometer, Z across it) whose principal axes are turned by
<code>axis_angle</code>, so a force along Z also shows on the sensor. Springs to the neighbouring
housings carry vibration along the arm: a defect at joint j rings strongest at sensor j and
weaker at j +/- 1, j +/- 2. The heavier lower housings ring lower.</p></html>"));
end HousingChain;

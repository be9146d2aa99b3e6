within GluonRobot;
model NewtonEuler "Recursive Newton-Euler inverse dynamics of the arm (standard DH), one evaluation"
  extends GluonRobot.Gluon6L3Data;
  input Real q[6](each unit = "rad") "joint angles";
  input Real qd[6](each unit = "rad/s") "joint speeds";
  input Real qdd[6](each unit = "rad/s2") "joint accelerations";
  input Real g[3](each unit = "m/s2") "gravity in the base frame";
  parameter Real payload(unit = "kg", min = 0) = 0 "point mass carried at the tool centre (tool_px, tool_py, tool_pz in frame 6)";
  output Real tau[6](each unit = "N.m") "joint torques of the rigid links";
  Real ct[6] "cos of the joint angles";
  Real st[6] "sin of the joint angles";
  Real wx[7](each unit = "rad/s") "angular velocity of frame k-1 (index k, base = 1), x in that frame";
  Real wy[7](each unit = "rad/s") "angular velocity, y";
  Real wz[7](each unit = "rad/s") "angular velocity, z";
  Real ex[7](each unit = "rad/s2") "angular acceleration of frame k-1, x in that frame";
  Real ey[7](each unit = "rad/s2") "angular acceleration, y";
  Real ez[7](each unit = "rad/s2") "angular acceleration, z";
  Real ax[7](each unit = "m/s2") "acceleration minus gravity of the origin of frame k-1, x";
  Real ay[7](each unit = "m/s2") "acceleration minus gravity, y";
  Real az[7](each unit = "m/s2") "acceleration minus gravity, z";
  Real wp[6](each unit = "m/s") "w . p of link i";
  Real ww[6](each unit = "1/s2") "|w|^2 of link i";
  Real wc[6](each unit = "m/s") "w . c (centre of mass) of link i";
  Real Fx[6](each unit = "N") "inertial force of link i, x in frame i";
  Real Fy[6](each unit = "N") "inertial force, y";
  Real Fz[6](each unit = "N") "inertial force, z";
  Real Nx[6](each unit = "N.m") "inertial moment about the centre of mass, x";
  Real Ny[6](each unit = "N.m") "inertial moment, y";
  Real Nz[6](each unit = "N.m") "inertial moment, z";
  Real fx[6](each unit = "N") "force of link i-1 on link i, x in frame i";
  Real fy[6](each unit = "N") "force, y";
  Real fz[6](each unit = "N") "force, z";
  Real nx[6](each unit = "N.m") "moment of link i-1 on link i about joint i, x in frame i";
  Real ny[6](each unit = "N.m") "moment, y";
  Real nz[6](each unit = "N.m") "moment, z";
  Real gfx[6](each unit = "N") "force of link i+1 on link i, x in frame i (zero for link 6)";
  Real gfy[6](each unit = "N") "force of link i+1, y";
  Real gfz[6](each unit = "N") "force of link i+1, z";
  Real gnx[6](each unit = "N.m") "moment of link i+1 on link i, x in frame i";
  Real gny[6](each unit = "N.m") "moment of link i+1, y";
  Real gnz[6](each unit = "N.m") "moment of link i+1, z";
  Real wt(unit = "m/s") "w . tool centre of link 6";
equation
  wx[1] = 0;
  wy[1] = 0;
  wz[1] = 0;
  ex[1] = 0;
  ey[1] = 0;
  ez[1] = 0;
  ax[1] = -g[1];
  ay[1] = -g[2];
  az[1] = -g[3];
  for i in 1:6 loop
    ct[i] = cos(q[i]);
    st[i] = sin(q[i]);
    // forward: quantities of frame i from frame i-1, rotated by R_i^T
    wx[i + 1] = ct[i] * wx[i] + st[i] * wy[i];
    wy[i + 1] = ca[i] * (ct[i] * wy[i] - st[i] * wx[i]) + sa[i] * (wz[i] + qd[i]);
    wz[i + 1] = sa[i] * (st[i] * wx[i] - ct[i] * wy[i]) + ca[i] * (wz[i] + qd[i]);
    ex[i + 1] = ct[i] * (ex[i] + wy[i] * qd[i]) + st[i] * (ey[i] - wx[i] * qd[i]);
    ey[i + 1] = ca[i] * (ct[i] * (ey[i] - wx[i] * qd[i]) - st[i] * (ex[i] + wy[i] * qd[i])) + sa[i] * (ez[i] + qdd[i]);
    ez[i + 1] = sa[i] * (st[i] * (ex[i] + wy[i] * qd[i]) - ct[i] * (ey[i] - wx[i] * qd[i])) + ca[i] * (ez[i] + qdd[i]);
    wp[i] = wx[i + 1] * px[i] + wy[i + 1] * py[i] + wz[i + 1] * pz[i];
    ww[i] = wx[i + 1] ^ 2 + wy[i + 1] ^ 2 + wz[i + 1] ^ 2;
    ax[i + 1] = ey[i + 1] * pz[i] - ez[i + 1] * py[i] + wx[i + 1] * wp[i] - px[i] * ww[i] + ct[i] * ax[i] + st[i] * ay[i];
    ay[i + 1] = ez[i + 1] * px[i] - ex[i + 1] * pz[i] + wy[i + 1] * wp[i] - py[i] * ww[i] + ca[i] * (ct[i] * ay[i] - st[i] * ax[i]) + sa[i] * az[i];
    az[i + 1] = ex[i + 1] * py[i] - ey[i + 1] * px[i] + wz[i + 1] * wp[i] - pz[i] * ww[i] + sa[i] * (st[i] * ax[i] - ct[i] * ay[i]) + ca[i] * az[i];
    // Newton and Euler for link i (centre of mass c, inertia about it, all in frame i)
    wc[i] = wx[i + 1] * cx[i] + wy[i + 1] * cy[i] + wz[i + 1] * cz[i];
    Fx[i] = link_mass[i] * (ey[i + 1] * cz[i] - ez[i + 1] * cy[i] + wx[i + 1] * wc[i] - cx[i] * ww[i] + ax[i + 1]);
    Fy[i] = link_mass[i] * (ez[i + 1] * cx[i] - ex[i + 1] * cz[i] + wy[i + 1] * wc[i] - cy[i] * ww[i] + ay[i + 1]);
    Fz[i] = link_mass[i] * (ex[i + 1] * cy[i] - ey[i + 1] * cx[i] + wz[i + 1] * wc[i] - cz[i] * ww[i] + az[i + 1]);
    Nx[i] = Ixx[i] * ex[i + 1] + Ixy[i] * ey[i + 1] + Ixz[i] * ez[i + 1] + wy[i + 1] * (Ixz[i] * wx[i + 1] + Iyz[i] * wy[i + 1] + Izz[i] * wz[i + 1]) - wz[i + 1] * (Ixy[i] * wx[i + 1] + Iyy[i] * wy[i + 1] + Iyz[i] * wz[i + 1]);
    Ny[i] = Ixy[i] * ex[i + 1] + Iyy[i] * ey[i + 1] + Iyz[i] * ez[i + 1] + wz[i + 1] * (Ixx[i] * wx[i + 1] + Ixy[i] * wy[i + 1] + Ixz[i] * wz[i + 1]) - wx[i + 1] * (Ixz[i] * wx[i + 1] + Iyz[i] * wy[i + 1] + Izz[i] * wz[i + 1]);
    Nz[i] = Ixz[i] * ex[i + 1] + Iyz[i] * ey[i + 1] + Izz[i] * ez[i + 1] + wx[i + 1] * (Ixy[i] * wx[i + 1] + Iyy[i] * wy[i + 1] + Iyz[i] * wz[i + 1]) - wy[i + 1] * (Ixx[i] * wx[i + 1] + Ixy[i] * wy[i + 1] + Ixz[i] * wz[i + 1]);
    // backward: what link i passes to link i-1, with the share of link i+1
    fx[i] = gfx[i] + Fx[i];
    fy[i] = gfy[i] + Fy[i];
    fz[i] = gfz[i] + Fz[i];
    nx[i] = gnx[i] + py[i] * gfz[i] - pz[i] * gfy[i] + (py[i] + cy[i]) * Fz[i] - (pz[i] + cz[i]) * Fy[i] + Nx[i];
    ny[i] = gny[i] + pz[i] * gfx[i] - px[i] * gfz[i] + (pz[i] + cz[i]) * Fx[i] - (px[i] + cx[i]) * Fz[i] + Ny[i];
    nz[i] = gnz[i] + px[i] * gfy[i] - py[i] * gfx[i] + (px[i] + cx[i]) * Fy[i] - (py[i] + cy[i]) * Fx[i] + Nz[i];
    tau[i] = sa[i] * ny[i] + ca[i] * nz[i];
  end for;
  // force and moment of link i+1 rotated into frame i by R_{i+1}
  for i in 1:5 loop
    gfx[i] = ct[i + 1] * fx[i + 1] - st[i + 1] * (ca[i + 1] * fy[i + 1] - sa[i + 1] * fz[i + 1]);
    gfy[i] = st[i + 1] * fx[i + 1] + ct[i + 1] * (ca[i + 1] * fy[i + 1] - sa[i + 1] * fz[i + 1]);
    gfz[i] = sa[i + 1] * fy[i + 1] + ca[i + 1] * fz[i + 1];
    gnx[i] = ct[i + 1] * nx[i + 1] - st[i + 1] * (ca[i + 1] * ny[i + 1] - sa[i + 1] * nz[i + 1]);
    gny[i] = st[i + 1] * nx[i + 1] + ct[i + 1] * (ca[i + 1] * ny[i + 1] - sa[i + 1] * nz[i + 1]);
    gnz[i] = sa[i + 1] * ny[i + 1] + ca[i + 1] * nz[i + 1];
  end for;
  // the payload on link 6: its inertial force and its moment about the origin of frame 6
  wt = wx[7] * tool_px + wy[7] * tool_py + wz[7] * tool_pz;
  gfx[6] = payload * (ey[7] * tool_pz - ez[7] * tool_py + wx[7] * wt - tool_px * ww[6] + ax[7]);
  gfy[6] = payload * (ez[7] * tool_px - ex[7] * tool_pz + wy[7] * wt - tool_py * ww[6] + ay[7]);
  gfz[6] = payload * (ex[7] * tool_py - ey[7] * tool_px + wz[7] * wt - tool_pz * ww[6] + az[7]);
  gnx[6] = tool_py * gfz[6] - tool_pz * gfy[6];
  gny[6] = tool_pz * gfx[6] - tool_px * gfz[6];
  gnz[6] = tool_px * gfy[6] - tool_py * gfx[6];
  annotation(Documentation(info="<html><p>Link frames as in standard DH: frame i sits at the
distal end of link i. Forward recursion of angular velocity, angular acceleration and linear
acceleration (gravity enters as a base acceleration -g, so <code>ax, ay, az</code> are specific
forces, what an accelerometer reads), then backward recursion of forces and moments; tau is the
moment about each joint axis z<sub>i-1</sub>. With qd = 0, g = 0 and qdd a unit vector, tau is a
column of the mass matrix. A payload is a point mass at the tool centre of link 6, whose force and
moment enter the backward recursion as those of a further body.</p></html>"));
end NewtonEuler;

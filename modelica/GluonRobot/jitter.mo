within GluonRobot;
function jitter "Smooth zero-mean random process of unit rms: three incommensurate sines"
  input Real t(unit = "s") "time";
  input Real u1 "phase of the first sine, in turns (a random number in [0, 1))";
  input Real u2 "phase of the second sine, in turns";
  input Real u3 "phase of the third sine, in turns";
  output Real e "value, rms 1 over long times";
protected
  Real w1 "angle of the first sine without its phase";
  Real w2;
  Real w3;
algorithm
  w1 := 6.283185307179586 * 2.3 * t;
  w2 := 6.283185307179586 * 5.9 * t;
  w3 := 6.283185307179586 * 13.7 * t;
  // sin(w + 2 pi u) by the angle-sum formula: the sines of t are the same in every call
  e := 0.8164965809277261 * (sin(w1) * cos(6.283185307179586 * u1) + cos(w1) * sin(6.283185307179586 * u1)
    + sin(w2) * cos(6.283185307179586 * u2) + cos(w2) * sin(6.283185307179586 * u2)
    + sin(w3) * cos(6.283185307179586 * u3) + cos(w3) * sin(6.283185307179586 * u3));
  annotation(Documentation(info="<html><p>Slip of the rolling elements makes ball-pass intervals
vary by 1-2 %. A smooth process (rather than an independent draw per impact) keeps the ball-pass
count a smooth state that any integrator resolves. The phases enter through the angle-sum
formula, so that a model calling it for many joints and races evaluates the three sines of t (and
their cosines) once, and the sines of the phases once per run.</p></html>"));
end jitter;

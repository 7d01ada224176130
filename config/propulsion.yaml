# Propulsion constants of the motor/ESC/propeller set (thesis 3.3.1). Geometry, mass and inertia
# are in config/airframe.urdf; nothing here duplicates them.
#
# Thrust per rotor T = c_T (delta - c_o)^2 [N], delta the normalised PWM in [0, 1] (thesis 3.16).
#   c_o: the thesis' static-thrust fit for the T-motor AirGear200 set (5.1.2) gives c_o = 2.575
#        on a 1..100 PWM scale, i.e. 0.02575 normalised.
#   c_T: chosen so that full command gives 5.1 N (520 g) per rotor, the "more than 500 g lift per
#        motor, over 3.3 thrust to weight" of thesis 5.1.2: 5.1 / (1 - 0.02575)^2 = 5.373 N.
#        (The thesis' c_T = 0.1954 g per PWM-unit^2 does not reproduce its own 500 g figure.)
# Reaction torque Q = c_Q T [N m] (thesis 3.17): c_Q = 0.016 m, typical of 5 inch two-blade
#   propellers (torque/thrust ratio from static bench data of 5x4.5 props: 0.012 to 0.02 m).
# motor_time_constant: first-order lag of the ESC/motor/prop thrust response, 20 to 30 ms as
#   measured on small ESC/motor sets (bench step responses of 22xx motors with 5 inch props).
# nominal_voltage: the bus voltage of the fits above (a 3S pack, 3.7 V per cell). The ESC turns
#   the command into a motor voltage delta * V_bus, so on another bus the rotor sees
#   delta V_bus / nominal_voltage (docs/power.md); the controller compensates (config/controller.yaml
#   power/voltage_compensation).
# rotor_spin: +1 = counter-clockwise seen from above (angular velocity along +z of base_link),
#   -1 = clockwise. Thesis figure 3.3 / the yaw row of C (3.24): rotors 1 and 3 make a positive
#   yaw reaction torque, so they spin clockwise.
propulsion:
  c_T: 5.373
  c_o: 0.02575
  c_Q: 0.016
  motor_time_constant: 0.025
  nominal_voltage: 11.1
  rotor_spin: [-1, 1, -1, 1]

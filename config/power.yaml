# Power models of the simulator (docs/power.md): which source feeds the bus is chosen by the
# scenario (its `power: {model: ...}`, default ideal = the fixed nominal bus of
# config/propulsion.yaml); a scenario's power block overrides any value below.
power:
  model: ideal
  # Rotor electrical load: 150 W per rotor at full command (a 22xx motor with a 5 inch prop on
  # 3S draws 12-15 A flat out), cubic in rotor speed, gives 93 W for the 0.6 kg hover plus the
  # avionics: the "about 100 W to hover" of thesis 7.3. Spin-up power J n dn/dt with J of a
  # 4 g 5 inch propeller and the bell (7e-6 kg m^2) makes a sudden throttle step draw the
  # 80-90 A spike of thesis figure 7.4.
  load:
    full_power: 150.0          # [W] per rotor
    rotor_inertia: 7.0e-6      # [kg m^2]
    full_speed: 2600.0         # [rad/s] at full command, nominal voltage
    motor_efficiency: 0.75
    avionics_power: 5.0        # [W]
  # Flight battery (free flight): 3S 1300 mAh, 30 mOhm pack (10 mOhm per cell).
  battery:
    cells: 3
    capacity_mah: 1300.0
    internal_resistance: 0.030
    initial_soc: 1.0
    soc_points: [0.0, 0.05, 0.1, 0.2, 0.3, 0.4, 0.5, 0.6, 0.7, 0.8, 0.9, 1.0]
    cell_ocv: [3.30, 3.50, 3.60, 3.70, 3.75, 3.79, 3.83, 3.87, 3.92, 3.98, 4.08, 4.20]
  # The tether of thesis chapter 7: 48 V, 10 m of twin 22 SWG copper, a 500 W 48-to-12 V
  # converter with a Schottky diode and a 22 mOhm resistor to the bus.
  tether:
    supply_voltage: 48.0       # [V]
    gauge_swg: 22
    length: 10.0               # [m], 20 m of conductor
    resistivity: 1.68e-8       # [ohm m], thesis 7.3
    density: 8960.0            # [kg/m^3], thesis 7.3
    insulation_mass_per_length: 0.004  # [kg/m] PVC of a twin 22 SWG flex
    drag_per_length: 0.01      # [N s/m per m]
    anchor: [0.0, 0.0, 0.0]    # [m] world, where the tether leaves the ground
    backup: true               # the 350 mAh backup battery on the bus (thesis 7.4)
    converter:
      output_voltage: 12.0     # [V]
      efficiency: 0.93
      power_limit: 500.0       # [W]
      # Over-current protection: 125 % of the 42 A rating (an assumption: the thesis reports
      # that 90 A trips it and 35 A does not).
      trip_current: 52.0       # [A]
      reset_time: 0.2          # [s] hiccup off-time
      min_input_voltage: 36.0  # [V] lockout, bottom of the 36-75 V input range
      diode_drop: 0.35         # [V]
      # Slope resistance of the Schottky with the board's wiring and the converter's load
      # regulation, fitted (with the backup's 21 mOhm) so that a 1 kW spike loads the converter
      # with the 35 A of thesis figure 7.7.
      diode_resistance: 0.0255 # [ohm]
      series_resistance: 0.022 # [ohm], thesis 7.4
  # Backup battery: 3S 350 mAh, 21 mOhm (7 mOhm per cell, a high-rate pack). It starts where the
  # unloaded converter leaves it, 11.65 V (3.88 V per cell, 60 %); in a long hover it drains on
  # to the loaded bus voltage (11.2 V, 30 %) over minutes.
  backup_battery:
    cells: 3
    capacity_mah: 350.0
    internal_resistance: 0.021
    initial_soc: 0.6

# power_monitor (docs/power.md): power/state from a power module's ADC channels in sysfs.
# value = (raw - offset) * scale. Example: a 12-bit ADC at 3.3 V behind a 1:5.5 divider for
# the bus voltage (3.3 / 4096 * 5.5 = 0.00443 V per count), a 40 mV/A Hall sensor centred at
# 1.65 V on another channel (3.3 / 4096 / 0.040 = 0.0201 A per count, zero at 2048).
voltage:
  path: /sys/bus/iio/devices/iio:device0/in_voltage0_raw
  scale: 0.00443
  offset: 0.0
current:
  path: /sys/bus/iio/devices/iio:device0/in_voltage1_raw   # empty: no current channel
  scale: 0.0201
  offset: 2048.0
location: battery        # battery; a tethered vehicle's monitor would publish tether/on etc.
rate: 20.0               # [Hz]
frames:
  body: base_link

model: os1-64
columns: 1024
rate_hz: 10
position_m: [0, 0, 1.8]
rpy_deg: [0, 5, 90]
noise:
  enabled: true
  sigma0_m: 0.01
  range_model: snr

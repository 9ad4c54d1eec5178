columns=2048
model: vlp-16
noise: {dropout: true, dropout_probability: 0.1}

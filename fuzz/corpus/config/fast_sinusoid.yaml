disturbance: {type: sinusoid, amplitude: [0.1, 0.1], frequency: [3.0e6, 1.0]}

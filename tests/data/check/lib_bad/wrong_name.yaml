name: right_name
shape: { box: [0.1, 0.1, 0.1] }

name: bad_utf8
shape: { box: [0.1, 0.1, 0.1] }
# café

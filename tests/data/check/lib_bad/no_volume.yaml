# a part whose shape is an open mesh (a flat sheet) and which gives no mass
name: no_volume
shape: { mesh: "open_sheet.obj" }
planes:
  Bottom: { normal: [0, 0, -1], point: [0, 0, 0] }
stable: [Bottom]

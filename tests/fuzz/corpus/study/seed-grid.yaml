base: base.yaml
vary:
  camera.shutter: [0.1, 0.25, 0.5]
  camera.spp: [1, 4]
outputs: [summary, truth]

camera: {fov: 1e-310}

"""scene.camera: the library's one camera from Python (docs/camera.md, "The camera model").

The projection is checked against the pinhole written again in numpy (conftest.Camera, from the
camera's eye, look_at, up and fov) and against K (R P + t) / z, OpenCV's projectPoints with
K_opencv against the package's pixels less 0.5, and the settings of the Scene (size, open,
shutter) reach the camera as they reach render().
"""
import numpy as np
import pytest

from conftest import R, Camera as PinholeCamera

YAML = """camera:
  preset: %s
  width: 320
  height: 180
  shutter_open: 0.1
  shutter: 0.02
  rolling_shutter: {readout: 0.03, direction: %s}
table:
  kind: pool
rack:
  kind: nine
shot:
  speed: 6
  aim: 3
sim:
  until: 0.3
balls:
  - {number: 0, at: [-0.9, 0.05]}
"""


@pytest.mark.parametrize("preset", ["broadcast", "overhead", "player", "rack"])
def test_project_is_the_pinhole_of_K_R_t(bs, preset):
    scene = bs.Scene.from_yaml(YAML % (preset, "top_to_bottom"))
    cam = scene.camera
    assert cam.preset == preset and cam.size == (320, 180) and cam.readout == 0.03
    assert cam.shutter_open == 0.1 and cam.shutter == 0.02 and cam.curve == {"kind": "box"}
    ref = PinholeCamera(cam.eye, cam.look_at, cam.up, cam.fov_deg, 320, 180)
    rng = np.random.default_rng(1)
    pts = np.c_[rng.uniform(-1.2, 1.2, 50), rng.uniform(-0.6, 0.6, 50), rng.uniform(0, 0.1, 50)]
    px, depth = cam.project(pts)
    assert np.abs(px - ref.project(pts)).max() < 1e-9
    C = pts @ cam.R.T + cam.t
    assert np.abs(depth - C[:, 2]).max() < 1e-12
    assert np.abs(px - (C @ cam.K.T)[:, :2] / C[:, 2:]).max() < 1e-9
    assert np.allclose(cam.R @ cam.R.T, np.eye(3), atol=1e-12) and np.linalg.det(cam.R) > 0
    assert np.allclose(cam.R[2], (cam.look_at - cam.eye) / np.linalg.norm(cam.look_at - cam.eye), atol=1e-12)
    one, z = cam.project(pts[0])
    assert one.shape == (2,) and np.array_equal(one, px[0]) and z == depth[0]


def test_opencv_projectPoints_with_K_opencv(bs):
    cv2 = pytest.importorskip("cv2")
    cam = bs.Scene.from_yaml(YAML % ("broadcast", "top_to_bottom")).camera
    pts = np.array([[0.3, 0.1, R], [-1.0, 0.5, 0.0], [1.2, -0.6, 0.04]])
    rvec, _ = cv2.Rodrigues(cam.R)
    got, _ = cv2.projectPoints(pts, rvec, cam.t, cam.K_opencv, None)
    px, _ = cam.project(pts)
    assert np.abs(got.reshape(-1, 2) - (px - 0.5)).max() < 1e-6


def test_settings_reach_the_camera_and_rows_open_in_readout_order(bs):
    scene = bs.Scene.from_yaml(YAML % ("overhead", "bottom_to_top"), size=(64, 36), shutter=0.01)
    cam = scene.camera
    assert cam.size == (64, 36) and cam.shutter == 0.01 and cam.readout_direction == "bottom_to_top"
    full = bs.Scene.from_yaml(YAML % ("overhead", "bottom_to_top")).camera
    assert abs(cam.K[1, 1] - full.K[1, 1] * 36 / 180) < 1e-9
    assert cam.row_time(35) == 0.1 and abs(cam.row_time(0) - (0.1 + 0.03 * 35 / 36)) < 1e-15
    assert np.isnan(cam.row_time(36))


def test_ball_pixel_under_the_rolling_shutter(bs):
    """The moving cue ball's centre at mid-exposure is where its own row saw it: the world time
    w = open + tau + readout * (rows before its row) / H, solved here by iteration over
    Trajectory.pose and the numpy pinhole."""
    scene = bs.Scene.from_yaml(YAML % ("broadcast", "top_to_bottom"))
    traj = scene.simulate()
    cam = scene.camera
    ref = PinholeCamera(cam.eye, cam.look_at, cam.up, cam.fov_deg, 320, 180)
    tau = cam.shutter / 2
    w = cam.shutter_open + tau
    for _ in range(60):
        y = ref.project(traj.pose(0, w)[0])[0, 1]
        w = cam.shutter_open + tau + cam.readout * (y - 0.5) / cam.height
    want = ref.project(traj.pose(0, w)[0])[0]
    px, depth, seen = cam.ball_pixel(traj, 0, tau)
    assert abs(seen - w) < 1e-12 and np.abs(px - want).max() < 1e-6
    # without the rolling shutter it is the plain projection at open + tau
    px0, _, seen0 = bs.Scene.from_yaml((YAML % ("broadcast", "top_to_bottom")).replace("readout: 0.03", "readout: 0")
                                       ).camera.ball_pixel(traj, 0, tau)
    assert seen0 == cam.shutter_open + tau
    assert np.abs(px0 - ref.project(traj.pose(0, seen0)[0])[0]).max() < 1e-9
    assert np.abs(px0 - px).max() > 1.0  # the readout moves it by pixels
    with pytest.raises(bs.InputError, match="no ball 12"):
        cam.ball_pixel(traj, 12, 0.0)

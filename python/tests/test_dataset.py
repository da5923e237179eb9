"""breakshot.dataset: a dataset written from a shot and read back (issue 18, item 5).

Checked independently: the COCO file's fields and types (what COCO readers use), each RLE
decoded here (column-major runs starting with zeros) back to the instance's mask, the mask
against the coverage (the ball with the largest coverage >= 1/2), the bounding boxes against
the mask, the keypoints against the camera (Camera.ball_pixel), K against the camera, the
16-bit mask PNG read with OpenCV, and a torch DataLoader over the Dataset where torch exists.
"""
import json

import numpy as np
import pytest

SCENE = """camera:
  preset: overhead
  width: 96
  height: 54
  shutter_open: 0.05
  shutter: 0.02
  spp: 4
  rolling_shutter: {readout: 0.01}
table:
  kind: pool
shot:
  speed: 4
  aim: 10
balls:
  - {number: 0, at: [-0.9, 0.0]}
  - {number: 3, at: [0.3, 0.2]}
  - {number: 5, at: [0.6, -0.3]}
"""


def decode_rle(rle):
    """COCO's uncompressed RLE, decoded here: runs alternate 0, 1, ... over column-major pixels."""
    h, w = rle["size"]
    flat = []
    for k, c in enumerate(rle["counts"]):
        flat += [k % 2] * c
    assert len(flat) == h * w
    return np.array(flat, dtype=bool).reshape(w, h).T


@pytest.fixture(scope="module")
def ds(bs, tmp_path_factory):
    root = tmp_path_factory.mktemp("ds")
    scene = bs.Scene.from_yaml(SCENE)
    traj = scene.simulate()
    assert bs.dataset.write(str(root), scene, traj, frames=2) == [0, 1]
    assert bs.dataset.write(str(root), scene, traj, frames=1, start=2, seed=5) == [2]
    return root, scene, traj


def test_coco_fields_types_and_rle(ds):
    root, scene, _ = ds
    coco = json.loads((root / "annotations.json").read_text())
    assert [im["id"] for im in coco["images"]] == [0, 1, 2]
    for im in coco["images"]:
        assert isinstance(im["file_name"], str) and im["width"] == 96 and im["height"] == 54
        assert (root / im["file_name"]).exists()
    assert coco["categories"][0]["id"] == 1 and coco["categories"][0]["keypoints"] == ["open", "middle", "close"]
    cats = {c["id"] for c in coco["categories"]}
    assert all(isinstance(c["id"], int) and isinstance(c["name"], str) for c in coco["categories"])
    assert all(isinstance(im[k], int) for im in coco["images"] for k in ("id", "width", "height"))
    image_ids = {im["id"] for im in coco["images"]}
    ids = [a["id"] for a in coco["annotations"]]
    assert len(ids) == len(set(ids)) and len(ids) >= 6
    for a in coco["annotations"]:
        assert isinstance(a["id"], int) and isinstance(a["image_id"], int) and a["category_id"] == 1
        assert a["image_id"] in image_ids and a["category_id"] in cats
        # the box of whole pixels: whole numbers, as BlenderProc writes them (COCO readers take ints and floats)
        assert a["iscrowd"] == 0 and len(a["bbox"]) == 4 and all(isinstance(v, int) for v in a["bbox"])
        assert isinstance(a["area"], int) and a["area"] > 0
        seg = a["segmentation"]
        assert seg["size"] == [54, 96] and all(isinstance(c, int) and c >= 0 for c in seg["counts"])
        assert sum(seg["counts"]) == 54 * 96
        m = decode_rle(seg)
        assert m.sum() == a["area"]
        full = np.array(__import__("breakshot").dataset.read_png(str(root / ("masks/%06d.png" % a["image_id"]))))
        assert np.array_equal(m, full == a["ball"] + 1)
        ys, xs = np.nonzero(m)
        assert a["bbox"] == [xs.min(), ys.min(), xs.max() + 1 - xs.min(), ys.max() + 1 - ys.min()]
        assert len(a["keypoints"]) == 9 and a["num_keypoints"] == 3


def test_frames_load_with_the_camera_and_the_truth(bs, ds):
    root, scene, traj = ds
    frames = bs.dataset.load(str(root))
    assert len(frames) == 3
    cam = scene.camera
    for i, f in enumerate(frames):
        assert f["image"].shape == (54, 96, 3) and f["image"].dtype == np.uint8
        assert f["mask"].shape == (54, 96) and f["mask"].dtype == np.uint16
        assert f["coverage"].shape == (54, 96, 3) and list(f["balls"]) == [0, 3, 5]
        cov = f["coverage"]
        best = cov.argmax(axis=2)
        want = np.where(cov.max(axis=2) >= 0.5, f["balls"][best] + 1, 0)
        assert np.array_equal(f["mask"], want)
        assert np.abs(f["K"] - cam.K).max() < 1e-12 and np.abs(f["R"] - cam.R).max() < 1e-12
        # the keypoints are the camera's ball pixels of frame i (open + i / fps)
        fcam = bs.camera.camera_of(scene, bs.image._render_def(scene, {"frames": 2 if i < 2 else 1, "frame": i % 2}, i % 2))
        for k, n in enumerate(f["numbers"]):
            for m, tau in enumerate((0, fcam.shutter / 2, fcam.shutter)):
                px, _, _ = fcam.ball_pixel(traj, int(n), tau)
                assert np.abs(f["keypoints"][k, m] - px).max() < 1e-5
        cue = f["meta"]["balls"][0]
        assert cue["number"] == 0 and cue["verdict"] in ("pass", "fail", "inconclusive")
        assert 0.5 < cue["visible_fraction"] <= 1.0 and cue["in_pocket"] is False
        assert abs(np.linalg.norm(cue["open"]["velocity_m_s"]) - 4) < 0.5
        # the image is the file the library wrote: read back by the library, the same pixels
        lib = bs.read_image(str(root / f["meta"]["image"])).rgb
        srgb = f["image"].astype(np.float64) / 255
        lin = np.where(srgb <= 0.04045, srgb / 12.92, ((srgb + 0.055) / 1.055) ** 2.4)
        assert np.abs(lin - lib).max() < 1e-5


def test_the_mask_reads_in_opencv_as_16_bits(ds):
    cv2 = pytest.importorskip("cv2")
    root, _, _ = ds
    m = cv2.imread(str(root / "masks/000000.png"), cv2.IMREAD_UNCHANGED)
    assert m.dtype == np.uint16 and set(np.unique(m)) <= {0, 1, 4, 6}
    assert np.array_equal(m, __import__("breakshot").dataset.read_png(str(root / "masks/000000.png")))


def test_a_torch_dataloader_iterates_the_dataset(bs, ds):
    torch = pytest.importorskip("torch")
    root, _, _ = ds
    loader = torch.utils.data.DataLoader(bs.dataset.Dataset(str(root)), batch_size=1,
                                         collate_fn=lambda batch: batch[0])
    n = 0
    for item in loader:
        assert item["image"].shape == (54, 96, 3)
        n += 1
    assert n == 3


@pytest.mark.parametrize("preset", ["broadcast", "overhead", "player", "rack"])
def test_dataset_pixels_are_the_truth_json_of_a_study(bs, tmp_path, preset):
    """The dataset JSON's pixel positions equal breakshot-study's truth.json for the same scene
    (truth.json is checked against a camera built independently from docs/camera.md in
    tests/test_truth.c), under a global and a rolling shutter in both directions and a
    trapezoid curve: to 0.01 px."""
    import subprocess
    from conftest import program
    for readout, direction, curve in ((0, "top_to_bottom", ""), (0.03, "top_to_bottom", ""),
                                      (0.03, "bottom_to_top", "  shutter_curve: {open: 0.004, close: 0.006}\n")):
        text = SCENE.replace("preset: overhead", "preset: " + preset).replace(
            "  rolling_shutter: {readout: 0.01}\n", "  rolling_shutter: {readout: %g, direction: %s}\n%s" % (readout, direction, curve))
        d = tmp_path / ("%g-%s" % (readout, direction))
        d.mkdir()
        (d / "s.yaml").write_text(text)
        (d / "st.yaml").write_text("base: s.yaml\noutputs: [truth]\n")
        subprocess.run([program("breakshot-study"), "st.yaml", "-o", "o", "-q"], cwd=d, check=True)
        truth = json.loads((d / "o/jobs/000000/truth.json").read_text())
        scene = bs.Scene.load(str(d / "s.yaml"))
        bs.dataset.write(str(d / "ds"), scene, frames=1, spp=1)
        meta = json.loads((d / "ds/frames/000000.json").read_text())
        assert meta["camera"]["K"] == truth["camera"]["K"] and meta["camera"]["R"] == truth["camera"]["R"]
        for tb, db in zip(truth["balls"], meta["balls"]):
            assert tb["number"] == db["number"]
            for name in ("open", "middle", "close"):
                assert np.abs(np.subtract(tb[name]["pixel_px"], db[name]["pixel_px"])).max() < 0.01


def test_a_study_dataset_loads(bs, tmp_path):
    """breakshot-study's `dataset` output (the same library writer) loads as a Dataset: its frames
    in job order, the arrays of the layout, the keypoints those of the frame's camera."""
    import subprocess
    from conftest import program
    (tmp_path / "s.yaml").write_text(SCENE)
    (tmp_path / "st.yaml").write_text("base: s.yaml\nvary:\n  shot.aim: [0, 10, 20]\noutputs: [dataset]\n")
    subprocess.run([program("breakshot-study"), "st.yaml", "-o", "o", "-q"], cwd=tmp_path, check=True)
    ds = bs.dataset.Dataset(tmp_path / "o")
    assert len(ds) == 3
    coco = json.loads((tmp_path / "o/annotations.json").read_text())
    assert [im["id"] for im in coco["images"]] == [0, 1, 2]
    scene = bs.Scene.load(str(tmp_path / "s.yaml"))
    for j in range(3):
        f = ds[j]
        assert f["meta"]["frame"] == j and f["meta"]["image"] == "jobs/%06d/rgb.png" % j
        assert f["image"].shape == (54, 96, 3) and f["mask"].dtype == np.uint16 and f["coverage"].shape == (54, 96, 3)
        assert np.abs(f["K"] - scene.camera.K).max() < 1e-12
        for a in coco["annotations"]:
            if a["image_id"] == j:
                m = decode_rle(a["segmentation"])
                assert np.array_equal(m, f["mask"] == a["ball"] + 1)

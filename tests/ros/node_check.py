#!/usr/bin/env python3
"""tristereo_node in a ROS graph of its own, and `tristereo infer --bag`, as a ROS user would
check them.

roscore on 127.0.0.1 (a free port, its own ROS_HOME), rendered triples from `tristereo synth`
published with their camera_info, and four nodes: tri-sgm on the triple, tri-sgm on the pair
(Left, Right), the network on the triple, tri-sgm on raw views with a calibration. Checks that
  - each DisparityImage equals `tristereo infer` on the same views (same method, range, threads),
    its geometry (f, T, range) that of the rig, unknown pixels below min_disparity;
  - the point cloud's depths are those of the disparity and near the rendered truth (within
    the method's error);
  - views whose stamps lie farther apart than the tolerance are not fused, and are counted;
  - raw views rectified in the node (~calib) give what `infer --calib` gives, and so do raw
    distorted views (plumb_bob D, K of their own) rectified by their camera_info, in the node (~raw)
    and in `infer --bag` on image_raw topics, within 0.5 px of the rectified views' EPE against
    the rendered truth;
  - compressed topics (~transport compressed; PNG) give what the raw ones give, JPEG topics what
    `infer` gives on their decoded views, Bayer topics what `infer --bag` gives; and bags of PNG,
    JPEG and Bayer topics run through `infer --bag` (PNG as the raw views, JPEG as its decoded
    views, Bayer within 0.6 px of the raw views' EPE against the rendered truth);
  - an L-shaped rig's node (~layout l-shaped: top topics, Top's baseline from its camera_info's
    P[7]) gives what `infer --top` gives;
  - sets that come faster than the network: the newest is computed, the rest dropped, counted;
  - an unknown parameter stops the node with an error naming it, a bad classical setting with
    infer's text (the settings of infer/method_options.h's table);
  - `infer --bag` on a bag of the same views (camera_info recorded beside them) writes the same
    disparities, into folders or as the node's messages into a bag, and `--shard K/3` gives each
    set in one part (one part empty).

Usage: node_check.py TRISTEREO_NODE TRISTEREO WORK_DIR
"""

import io
import json
import os
import shutil
import socket
import subprocess
import sys
import time

import numpy as np
from PIL import Image

NODE, TOOL, WORK = sys.argv[1:4]
shutil.rmtree(WORK, ignore_errors=True)
os.makedirs(WORK)


def free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


PORT = free_port()
os.environ.update(ROS_MASTER_URI=f"http://127.0.0.1:{PORT}", ROS_IP="127.0.0.1",
                  ROS_HOME=os.path.join(WORK, "ros_home"),
                  ROS_LOG_DIR=os.path.join(WORK, "ros_log"))
os.environ.pop("ROS_HOSTNAME", None)
os.environ["ROSCONSOLE_STDOUT_LINE_BUFFERED"] = "1"  # the nodes' lines in graph.log as they come

import rosgraph  # noqa: E402  (after the environment that names the master)
import rospy  # noqa: E402
from diagnostic_msgs.msg import DiagnosticArray  # noqa: E402
from sensor_msgs.msg import CameraInfo, CompressedImage, Image as ImageMsg, PointCloud2  # noqa: E402
from stereo_msgs.msg import DisparityImage  # noqa: E402

failures = []
T0 = time.time()


def check(ok, what):
    print(("ok   " if ok else "FAIL ") + f"[{time.time() - T0:.1f}s] " + what, flush=True)
    if not ok:
        failures.append(what)


def read_pfm(path):
    with open(path, "rb") as f:
        assert f.readline().strip() == b"Pf"
        w, h = map(int, f.readline().split())
        scale = float(f.readline())
        data = np.frombuffer(f.read(), dtype="<f4" if scale < 0 else ">f4")
    return data.reshape(h, w)[::-1].astype(np.float32)


def run(args):
    subprocess.run([TOOL, "--threads", "1"] + args, check=True, stdout=subprocess.DEVNULL)


# The scenes and the reference disparities of the command line.
SYNTH = os.path.join(WORK, "synth")
run(["synth", "--out", SYNTH, "--count", "2", "--height", "96", "--width", "192", "--seed", "5",
     "--focal", "550",
     "--no-preview"])
with open(os.path.join(SYNTH, "rig.json")) as f:
    RIG = json.load(f)
VIEWS = {cam: [os.path.join(SYNTH, folder, f"{i:06d}.png") for i in range(2)]
         for cam, folder in (("left", "Left"), ("middle", "Middle"), ("right", "Right"))}
MAXDISP = 48
REFERENCE = {}
for name, method, pair in (("tri", "tri-sgm", False), ("pair", "tri-sgm", True),
                           ("net", "net", False)):
    for i in range(2):
        out = os.path.join(WORK, f"ref_{name}_{i}")
        views = ["--left", VIEWS["left"][i], "--right", VIEWS["right"][i]]
        if not pair:
            views += ["--middle", VIEWS["middle"][i]]
        run(["infer", "--method", method, "--maxdisp", str(MAXDISP), "--rig",
             os.path.join(SYNTH, "rig.json"), "--out", out, "--no-png", "--no-color", "--no-ply",
             "--no-depth"] + views)
        REFERENCE[(name, i)] = read_pfm(os.path.join(out, "disparity.pfm"))

OFFSET = {"left": 0.0, "middle": RIG["baseline_lm"], "right": RIG["baseline_lr"]}

# An L-shaped rig (Top above Left) of the same focal length and L-R baseline: its node
# (~layout l-shaped, top topics, Top's camera_info P[7] = f b_LT) against `infer --top`.
SYNTH_L = os.path.join(WORK, "synth_l_shaped")
run(["synth", "--out", SYNTH_L, "--count", "2", "--height", "96", "--width", "192", "--seed", "5",
     "--focal", "550", "--layout", "l-shaped", "--no-preview"])
with open(os.path.join(SYNTH_L, "rig.json")) as f:
    RIG_L = json.load(f)
VIEWS_L = {cam: [os.path.join(SYNTH_L, folder, f"{i:06d}.png") for i in range(2)]
           for cam, folder in (("left", "Left"), ("top", "Top"), ("right", "Right"))}
for i in range(2):
    out = os.path.join(WORK, f"ref_lshaped_{i}")
    run(["infer", "--method", "tri-sgm", "--maxdisp", str(MAXDISP), "--rig",
         os.path.join(SYNTH_L, "rig.json"), "--out", out, "--no-png", "--no-color", "--no-ply",
         "--no-depth", "--left", VIEWS_L["left"][i], "--top", VIEWS_L["top"][i], "--right",
         VIEWS_L["right"][i]])
    REFERENCE[("lshaped", i)] = read_pfm(os.path.join(out, "disparity.pfm"))


def l_shaped_messages(cam, i, stamp_s):
    """The L-shaped rig's camera `cam` (left, top, right): its camera_info and rgb8 image."""
    pixels = np.asarray(Image.open(VIEWS_L[cam][i]).convert("RGB"))
    info, msg = CameraInfo(), ImageMsg()
    for m in (info, msg):
        m.header.stamp, m.header.frame_id = rospy.Time.from_sec(stamp_s), "left_optical"
        m.height, m.width = pixels.shape[:2]
    f = RIG_L["focal_px"]
    tx = -f * RIG_L["baseline_lr"] if cam == "right" else 0.0
    ty = f * RIG_L["baseline_lt"] if cam == "top" else 0.0
    info.P = [f, 0, RIG_L["cx"], tx, 0, f, RIG_L["cy"], ty, 0, 0, 1, 0]
    msg.encoding, msg.step = "rgb8", pixels.shape[1] * 3
    msg.data = pixels.tobytes()
    return info, msg


def opencv_matrix(name, rows, cols, values):
    data = ", ".join(repr(float(v)) for v in values)
    return (f"{name}: !!opencv-matrix\n   rows: {rows}\n   cols: {cols}\n   dt: d\n"
            f"   data: [ {data} ]\n")


# A calibration whose rectification is the identity (the rendered views are rectified already):
# the node's raw path (~calib, image_raw) must give what `infer --calib` gives.
CALIB = os.path.join(WORK, "calib.yaml")
with open(CALIB, "w") as f:
    fx, cx, cy = RIG["focal_px"], RIG["cx"], RIG["cy"]
    K = [fx, 0, cx, 0, fx, cy, 0, 0, 1]
    text = "%YAML:1.0\n---\n"
    text += f"image_width: {RIG['width']}\nimage_height: {RIG['height']}\n"
    for k, cam in ((1, "left"), (2, "middle"), (3, "right")):
        text += opencv_matrix(f"K{k}", 3, 3, K) + opencv_matrix(f"D{k}", 1, 5, [0] * 5)
        text += opencv_matrix(f"R{k}", 3, 3, [1, 0, 0, 0, 1, 0, 0, 0, 1])
        text += opencv_matrix(f"P{k}", 3, 4, [fx, 0, cx, -fx * OFFSET[cam], 0, fx, cy, 0, 0, 0, 1, 0])
    for name, t in (("12", RIG["baseline_lm"]), ("13", RIG["baseline_lr"])):
        text += opencv_matrix(f"R{name}", 3, 3, [1, 0, 0, 0, 1, 0, 0, 0, 1])
        text += opencv_matrix(f"T{name}", 3, 1, [-t, 0, 0])
    text += opencv_matrix("Q", 4, 4, [1, 0, 0, -cx, 0, 1, 0, -cy, 0, 0, 0, fx,
                                      0, 0, 1 / RIG["baseline_lr"], 0])
    text += f"ratio: {RIG['baseline_lr'] / RIG['baseline_lm']}\nviews: 0\n"
    text += "".join(f"{k}: 0.\n" for k in ("rms_camera1", "rms_camera2", "rms_camera3",
                                             "rms_stereo_12", "rms_stereo_13"))
    f.write(text)
run(["infer", "--method", "tri-sgm", "--maxdisp", str(MAXDISP), "--calib", CALIB, "--out",
     os.path.join(WORK, "ref_raw_0"), "--no-png", "--no-color", "--no-ply", "--no-depth",
     "--left", VIEWS["left"][0], "--middle", VIEWS["middle"][0], "--right", VIEWS["right"][0]])
REFERENCE[("raw", 0)] = read_pfm(os.path.join(WORK, "ref_raw_0", "disparity.pfm"))


def camera_messages(cam, i, stamp_s, middle_at=1.0):
    """Camera `cam`'s camera_info (a rectified projection) and rgb8 image of sample i; Middle's
    baseline times `middle_at` (another rig's ratio)."""
    pixels = np.asarray(Image.open(VIEWS[cam][i]).convert("RGB"))
    stamp = rospy.Time.from_sec(stamp_s)
    info = CameraInfo()
    info.header.stamp, info.header.frame_id = stamp, "left_optical"
    info.height, info.width = pixels.shape[:2]
    f = RIG["focal_px"]
    offset = OFFSET[cam] * (middle_at if cam == "middle" else 1.0)
    info.P = [f, 0, RIG["cx"], -f * offset, 0, f, RIG["cy"], 0, 0, 0, 1, 0]
    msg = ImageMsg()
    msg.header.stamp, msg.header.frame_id = stamp, "left_optical"
    msg.height, msg.width = pixels.shape[:2]
    msg.encoding, msg.step = "rgb8", pixels.shape[1] * 3
    msg.data = pixels.tobytes()
    return info, msg


def compressed_message(cam, i, stamp_s, kind):
    """Camera `cam`'s view of sample i as compressed_image_transport publishes it (PNG or JPEG)."""
    pixels = Image.open(VIEWS[cam][i]).convert("RGB")
    buffer = io.BytesIO()
    pixels.save(buffer, "PNG" if kind == "png" else "JPEG", quality=95)
    msg = CompressedImage()
    msg.header.stamp, msg.header.frame_id = rospy.Time.from_sec(stamp_s), "left_optical"
    msg.format = f"rgb8; {kind} compressed bgr8"
    msg.data = buffer.getvalue()
    return msg


def bayer_message(cam, i, stamp_s):
    """Camera `cam`'s view of sample i as a Bayer RGGB sensor's raw image (bayer_rggb8)."""
    rgb = np.asarray(Image.open(VIEWS[cam][i]).convert("RGB"))
    mosaic = np.empty(rgb.shape[:2], np.uint8)
    mosaic[0::2, 0::2] = rgb[0::2, 0::2, 0]
    mosaic[0::2, 1::2] = rgb[0::2, 1::2, 1]
    mosaic[1::2, 0::2] = rgb[1::2, 0::2, 1]
    mosaic[1::2, 1::2] = rgb[1::2, 1::2, 2]
    msg = ImageMsg()
    msg.header.stamp, msg.header.frame_id = rospy.Time.from_sec(stamp_s), "left_optical"
    msg.height, msg.width = mosaic.shape
    msg.encoding, msg.step, msg.data = "bayer_rggb8", mosaic.shape[1], mosaic.tobytes()
    return msg


def disparity_of(m):
    return np.frombuffer(bytes(m.image.data), dtype="<f4").reshape(m.image.height, m.image.width)


def same_as_reference(d, ref, min_disparity=None):
    """Equal where the reference knows the disparity; unknown where it does not: 0 in files,
    below min_disparity in a DisparityImage."""
    known = ref > 0
    diff = float(np.abs(d[known] - ref[known]).max()) if known.any() else 0.0
    unknown = d[~known] <= 0 if min_disparity is None else d[~known] < min_disparity
    return d.shape == ref.shape and diff <= 1e-4 and bool(unknown.all()), diff


# A recorded drive: sets at 100 s and 102 s, and a Middle frame at 101.5 s that matches none.
import rosbag  # noqa: E402

BAG = os.path.join(WORK, "drive.bag")
with rosbag.Bag(BAG, "w") as bag:
    for i, stamp, cams in ((0, 100.0, ("left", "middle", "right")), (1, 101.5, ("middle",)),
                           (1, 102.0, ("left", "middle", "right"))):
        for cam in cams:
            info, image = camera_messages(cam, i, stamp)
            bag.write(f"/{cam}/camera_info", info, info.header.stamp)
            bag.write(f"/{cam}/image_rect", image, image.header.stamp)
TOPICS = ["/left/image_rect", "/middle/image_rect", "/right/image_rect"]
for name, topics in (("tri", TOPICS), ("pair", [TOPICS[0], TOPICS[2]])):
    out = os.path.join(WORK, f"bag_{name}")
    run(["infer", "--bag", BAG, "--topics"] + topics + ["--method", "tri-sgm", "--maxdisp",
                                                         str(MAXDISP), "--out", out])
    for i, stamp in ((0, "100.000000000"), (1, "102.000000000")):
        ok, diff = same_as_reference(read_pfm(os.path.join(out, stamp, "disparity.pfm")),
                                     REFERENCE[(name, i)])
        check(ok and os.path.exists(os.path.join(out, stamp, "depth.pfm")),
              f"infer --bag, {name} set {i}: `infer`'s disparity (max difference {diff:.2e} px) "
              f"and depth from the bag's camera_info")
    check(sorted(os.listdir(out)) == ["100.000000000", "102.000000000"],
          f"infer --bag, {name}: one folder per set, the unmatched frame in none")
# An L-shaped rig's drive: under its rig.json the second topic is Top, as the node's ~layout.
L_BAG = os.path.join(WORK, "l_shaped.bag")
with rosbag.Bag(L_BAG, "w") as bag:
    for cam in ("left", "top", "right"):
        info, image = l_shaped_messages(cam, 0, 100.0)
        bag.write(f"/{cam}/camera_info", info, info.header.stamp)
        bag.write(f"/{cam}/image_rect", image, image.header.stamp)
out = os.path.join(WORK, "bag_l_shaped")
run(["infer", "--bag", L_BAG, "--topics", "/left/image_rect", "/top/image_rect",
     "/right/image_rect", "--rig", os.path.join(SYNTH_L, "rig.json"), "--method", "tri-sgm",
     "--maxdisp", str(MAXDISP), "--out", out])
ok, diff = same_as_reference(read_pfm(os.path.join(out, "100.000000000", "disparity.pfm")),
                             REFERENCE[("lshaped", 0)])
check(ok, f"infer --bag of an L-shaped rig (--rig): `infer --top`'s disparity (max difference "
          f"{diff:.2e} px)")
# Without a rig file: the second camera_info's vertical baseline (P[7]) makes the rig L-shaped.
out = os.path.join(WORK, "bag_l_shaped_info")
run(["infer", "--bag", L_BAG, "--topics", "/left/image_rect", "/top/image_rect",
     "/right/image_rect", "--method", "tri-sgm", "--maxdisp", str(MAXDISP), "--out", out])
ok, diff = same_as_reference(read_pfm(os.path.join(out, "100.000000000", "disparity.pfm")),
                             REFERENCE[("lshaped", 0)])
check(ok, f"infer --bag of an L-shaped rig, by its camera_info: `infer --top`'s disparity (max "
          f"difference {diff:.2e} px)")
# Three shards of the drive's two sets (one part empty): each set once, as the whole run gives it.
served = []
for k in (1, 2, 3):
    out = os.path.join(WORK, f"bag_shard_{k}")
    run(["infer", "--bag", BAG, "--topics"] + TOPICS + ["--method", "tri-sgm", "--maxdisp",
                                                         str(MAXDISP), "--shard", f"{k}/3",
                                                         "--out", out])
    for stamp in (os.listdir(out) if os.path.isdir(out) else []):
        same, _ = same_as_reference(read_pfm(os.path.join(out, stamp, "disparity.pfm")),
                                    read_pfm(os.path.join(WORK, "bag_tri", stamp,
                                                          "disparity.pfm")))
        served.append((stamp, same))
check(sorted(served) == [("100.000000000", True), ("102.000000000", True)],
      f"infer --bag --shard K/3: each set in one part, as the whole run gives it: {served}")
for args, expected in (([BAG, "--topics", TOPICS[0], "/nope"], "no topic /nope (it holds /left/"),
                       ([VIEWS["left"][0], "--topics"] + TOPICS, "not a readable ROS 1 bag"),
                       ([BAG, "--topics", TOPICS[0], "/left/camera_info"],
                        "holds sensor_msgs/CameraInfo, not sensor_msgs/Image")):
    bad = subprocess.run([TOOL, "infer", "--bag"] + args + ["--method", "tri-sgm", "--out",
                                                           os.path.join(WORK, "bad")],
                         capture_output=True, text=True)
    said = (bad.stdout + bad.stderr).strip()
    check(bad.returncode != 0 and expected in said,
          f"infer --bag refuses: {said.splitlines()[-1][:150] if said else '(nothing)'}")
OUT_BAG = os.path.join(WORK, "out.bag")
run(["infer", "--bag", BAG, "--topics"] + TOPICS + ["--method", "tri-sgm", "--maxdisp",
                                                     str(MAXDISP), "--out", OUT_BAG])
with rosbag.Bag(OUT_BAG) as bag:
    written = {}
    for topic, m, _ in bag.read_messages():
        written.setdefault(topic, {})[round(m.header.stamp.to_sec(), 3)] = m
for i, stamp in ((0, 100.0), (1, 102.0)):
    m = written.get("/tristereo/disparity", {}).get(stamp)
    ok, diff = same_as_reference(disparity_of(m), REFERENCE[("tri", i)], m.min_disparity) \
        if m else (False, float("nan"))
    check(ok and stamp in written.get("/tristereo/points2", {}) and
          stamp in written.get("/tristereo/depth", {}),
          f"infer --bag --out out.bag, set {i}: the DisparityImage is `infer`'s (max difference "
          f"{diff:.2e} px), with points2 and depth, stamped as the views")

# Compressed and Bayer recordings: PNG topics (and one left raw: the topics may mix kinds) give
# `infer`'s disparity exactly; JPEG topics (quality 95) give what `infer` gives on the views
# PIL decodes from the same bytes; Bayer RGGB views, debayered, stay near the raw views' accuracy
# against the rendered truth (on 2026-12-24: EPE 1.13 and 1.75 px against 0.87 and 1.31).
def epe_to_truth(d, i, margin=0):
    """EPE against the rendered truth, `margin` px of the border left out."""
    truth = read_pfm(os.path.join(SYNTH, "Disparity", f"{i:06d}.pfm"))
    h, w = truth.shape
    d, truth = d[margin:h - margin, margin:w - margin], truth[margin:h - margin, margin:w - margin]
    return float(np.abs(d[truth > 0] - truth[truth > 0]).mean())


for kind in ("png", "jpeg", "bayer"):
    bag_path = os.path.join(WORK, f"drive_{kind}.bag")
    with rosbag.Bag(bag_path, "w") as bag:
        for i, stamp in ((0, 100.0), (1, 102.0)):
            for cam in ("left", "middle", "right"):
                info, image = camera_messages(cam, i, stamp)
                bag.write(f"/{cam}/camera_info", info, info.header.stamp)
                if kind == "bayer":
                    bag.write(f"/{cam}/image_raw", bayer_message(cam, i, stamp), info.header.stamp)
                elif kind == "png" and cam == "left":
                    bag.write(f"/{cam}/image_rect", image, info.header.stamp)
                else:
                    m = compressed_message(cam, i, stamp, kind)
                    bag.write(f"/{cam}/image_rect/compressed", m, info.header.stamp)
                    if kind == "jpeg":  # the views PIL decodes from the same bytes
                        decoded = os.path.join(WORK, f"jpeg_{cam}_{i}.png")
                        Image.open(io.BytesIO(m.data)).save(decoded)
    topics = ([f"/{c}/image_raw" for c in ("left", "middle", "right")] if kind == "bayer" else
              ["/left/image_rect" if kind == "png" else "/left/image_rect/compressed",
               "/middle/image_rect/compressed", "/right/image_rect/compressed"])
    out = os.path.join(WORK, f"bag_{kind}")
    run(["infer", "--bag", bag_path, "--topics"] + topics + ["--method", "tri-sgm", "--maxdisp",
                                                             str(MAXDISP), "--out", out])
    for i, stamp in ((0, "100.000000000"), (1, "102.000000000")):
        d = read_pfm(os.path.join(out, stamp, "disparity.pfm"))
        if kind == "png":
            ok, diff = same_as_reference(d, REFERENCE[("tri", i)])
            check(ok, f"infer --bag on PNG-compressed topics (beside a raw one), set {i}: "
                      f"`infer`'s disparity (max difference {diff:.2e} px)")
        elif kind == "jpeg":
            one = os.path.join(WORK, f"jpeg_ref_{i}")
            run(["infer", "--method", "tri-sgm", "--maxdisp", str(MAXDISP), "--out", one,
                 "--no-png", "--no-color", "--no-ply", "--no-depth"] +
                [a for cam in ("left", "middle", "right")
                 for a in (f"--{cam}", os.path.join(WORK, f"jpeg_{cam}_{i}.png"))])
            REFERENCE[("jpeg", i)] = read_pfm(os.path.join(one, "disparity.pfm"))
            ok, diff = same_as_reference(d, REFERENCE[("jpeg", i)])
            check(ok, f"infer --bag on JPEG topics, set {i}: `infer`'s disparity on the decoded "
                      f"views (max difference {diff:.2e} px); EPE {epe_to_truth(d, i):.3f} px "
                      f"against the raw views' {epe_to_truth(REFERENCE[('tri', i)], i):.3f}")
        else:
            REFERENCE[("bayer", i)] = d  # the node's Bayer topics must give the same
            bayer, raw = epe_to_truth(d, i), epe_to_truth(REFERENCE[("tri", i)], i)
            check(bayer <= raw + 0.6, f"infer --bag on Bayer RGGB topics, set {i}: EPE "
                                      f"{bayer:.3f} px against the raw views' {raw:.3f}")

# Raw, distorted cameras: each rendered (rectified) view distorted here through its camera's own
# K and plumb_bob D (R = I, P the rectified rig's), recorded on image_raw beside the raw cameras'
# camera_info. `infer --bag` rectifies them by that camera_info: the disparity of `infer --calib`
# with the same K, D, R, P on the same raw files, and near the rendered truth.
DISTORTION = {"left": [-0.12, 0.05, 0.001, -0.0008, 0.0],
              "middle": [-0.10, 0.03, -0.0006, 0.0005, 0.0],
              "right": [-0.14, 0.06, 0.0009, 0.0004, 0.0]}
RAW_K = {cam: [RIG["focal_px"] * (1.03 + 0.01 * k), 0, RIG["cx"] + 2.5 - k, 0,
               RIG["focal_px"] * (1.025 + 0.01 * k), RIG["cy"] - 1.5 + k, 0, 0, 1]
         for k, cam in enumerate(("left", "middle", "right"))}


def distorted(rectified, cam):
    """The raw camera's image of a rectified view: each raw pixel undistorted (OpenCV's fixed-point
    iteration), projected by P and the rectified view sampled there (bilinear; black outside)."""
    k1, k2, p1, p2, k3 = DISTORTION[cam]
    fx, _, cx, _, fy, cy = RAW_K[cam][:6]
    h, w = rectified.shape[:2]
    v, u = np.mgrid[0:h, 0:w].astype(np.float64)
    xd, yd = (u - cx) / fx, (v - cy) / fy
    x, y = xd.copy(), yd.copy()
    for _ in range(30):
        r2 = x * x + y * y
        radial = 1 + k1 * r2 + k2 * r2 * r2 + k3 * r2 ** 3
        x = (xd - (2 * p1 * x * y + p2 * (r2 + 2 * x * x))) / radial
        y = (yd - (p1 * (r2 + 2 * y * y) + 2 * p2 * x * y)) / radial
    ur, vr = RIG["focal_px"] * x + RIG["cx"], RIG["focal_px"] * y + RIG["cy"]
    x0, y0 = np.floor(ur).astype(int), np.floor(vr).astype(int)
    ax, ay = (ur - x0)[..., None], (vr - y0)[..., None]
    inside = ((x0 >= 0) & (y0 >= 0) & (x0 + 1 < w) & (y0 + 1 < h))[..., None]
    x0, y0 = np.clip(x0, 0, w - 2), np.clip(y0, 0, h - 2)
    img = rectified.astype(np.float64)
    out = ((1 - ax) * (1 - ay) * img[y0, x0] + ax * (1 - ay) * img[y0, x0 + 1] +
           (1 - ax) * ay * img[y0 + 1, x0] + ax * ay * img[y0 + 1, x0 + 1])
    return np.clip(np.rint(out * inside), 0, 255).astype(np.uint8)


RAW_CALIB = os.path.join(WORK, "calib_distorted.yaml")
with open(CALIB) as f:
    text = f.read()
for k, cam in ((1, "left"), (2, "middle"), (3, "right")):
    fx = RIG["focal_px"]
    K = [fx, 0, RIG["cx"], 0, fx, RIG["cy"], 0, 0, 1]
    text = text.replace(opencv_matrix(f"K{k}", 3, 3, K), opencv_matrix(f"K{k}", 3, 3, RAW_K[cam]))
    text = text.replace(opencv_matrix(f"D{k}", 1, 5, [0] * 5),
                        opencv_matrix(f"D{k}", 1, 5, DISTORTION[cam]))
with open(RAW_CALIB, "w") as f:
    f.write(text)
DISTORTED = {(cam, i): distorted(np.asarray(Image.open(VIEWS[cam][i]).convert("RGB")), cam)
             for cam in ("left", "middle", "right") for i in range(2)}


def distorted_messages(cam, i, stamp_s):
    """The raw camera's camera_info (plumb_bob D, K, R = I, P) and its rgb8 image of sample i."""
    info, image = camera_messages(cam, i, stamp_s)
    image.data = DISTORTED[(cam, i)].tobytes()
    info.distortion_model, info.D, info.K = "plumb_bob", DISTORTION[cam], RAW_K[cam]
    info.R = [1, 0, 0, 0, 1, 0, 0, 0, 1]
    return info, image


raw_bag = os.path.join(WORK, "drive_distorted.bag")
with rosbag.Bag(raw_bag, "w") as bag:
    for i, stamp in ((0, 100.0), (1, 102.0)):
        for cam in ("left", "middle", "right"):
            Image.fromarray(DISTORTED[(cam, i)]).save(os.path.join(WORK, f"distorted_{cam}_{i}.png"))
            info, image = distorted_messages(cam, i, stamp)
            bag.write(f"/{cam}/camera_info", info, info.header.stamp)
            bag.write(f"/{cam}/image_raw", image, info.header.stamp)
out = os.path.join(WORK, "bag_distorted")
run(["infer", "--bag", raw_bag, "--topics", "/left/image_raw", "/middle/image_raw",
     "/right/image_raw", "--method", "tri-sgm", "--maxdisp", str(MAXDISP), "--out", out])
for i, stamp in ((0, "100.000000000"), (1, "102.000000000")):
    d = read_pfm(os.path.join(out, stamp, "disparity.pfm"))
    one = os.path.join(WORK, f"distorted_ref_{i}")
    run(["infer", "--method", "tri-sgm", "--maxdisp", str(MAXDISP), "--calib", RAW_CALIB, "--out",
         one, "--no-png", "--no-color", "--no-ply", "--no-depth"] +
        [a for cam in ("left", "middle", "right")
         for a in (f"--{cam}", os.path.join(WORK, f"distorted_{cam}_{i}.png"))])
    REFERENCE[("distorted", i)] = read_pfm(os.path.join(one, "disparity.pfm"))
    ok, diff = same_as_reference(d, REFERENCE[("distorted", i)])
    # Inside the border that the raw cameras (3-5 % longer focal lengths) do not see.
    rectified, raw = epe_to_truth(d, i, 8), epe_to_truth(REFERENCE[("tri", i)], i, 8)
    check(ok, f"infer --bag on distorted image_raw topics, set {i}: `infer --calib`'s disparity "
              f"on the same raw views (max difference {diff:.2e} px)")
    check(rectified <= raw + 0.5, f"infer --bag on distorted image_raw topics, set {i}: EPE "
                                  f"{rectified:.3f} px against the rectified views' {raw:.3f} "
                                  f"(8 px of the border left out)")

logs = open(os.path.join(WORK, "graph.log"), "w")
procs = []


def start(args):
    p = subprocess.Popen(args, stdout=logs, stderr=subprocess.STDOUT)
    procs.append(p)
    return p


def stop_all():
    for p in reversed(procs):
        if p.poll() is None:
            p.terminate()
    for p in procs:
        try:
            p.wait(timeout=15)
        except subprocess.TimeoutExpired:
            p.kill()


def wait_for(condition, seconds, what):
    end = time.time() + seconds
    while time.time() < end:
        if condition():
            return True
        time.sleep(0.05)
    check(False, f"{what} within {seconds} s")
    return False


try:
    start(["roscore", "-p", str(PORT)])
    master = rosgraph.Master("/node_check")
    wait_for(master.is_online, 30, "roscore starts")

    # An unknown parameter: the node stops with its name.
    bad = subprocess.run([NODE, "__name:=tristereo_bad", "_methd:=tri-sgm"], capture_output=True,
                         text=True, timeout=60)
    check(bad.returncode != 0 and "tristereo_bad/methd: unknown" in bad.stdout + bad.stderr,
          "an unknown parameter stops the node with its name: " +
          (bad.stdout + bad.stderr).strip().splitlines()[-1][:160])

    # A classical setting is bound by infer's table: a bad value has infer's text.
    bad = subprocess.run([NODE, "__name:=tristereo_bad_value", "_census_weight:=20"],
                         capture_output=True, text=True, timeout=60)
    check(bad.returncode != 0 and "tristereo_bad_value/census_weight: must be between 0 and 16, not 20"
          in bad.stdout + bad.stderr,
          "a bad classical setting stops the node with infer's text: " +
          (bad.stdout + bad.stderr).strip().splitlines()[-1][:160])

    # The network's settings likewise (infer/predictor_options.h).
    bad = subprocess.run([NODE, "__name:=tristereo_bad_net", "_method:=net",
                          "_matcher_holes:=fill"], capture_output=True, text=True, timeout=60)
    check(bad.returncode != 0 and "tristereo_bad_net/matcher_holes: must be network, bounded or "
          "background, not 'fill'" in bad.stdout + bad.stderr,
          "a bad network setting stops the node with infer's text: " +
          (bad.stdout + bad.stderr).strip().splitlines()[-1][:160])

    common = ["_maxdisp:=%d" % MAXDISP, "_threads:=1", "_slop:=0.01"]
    # The table's settings at their defaults (ints, floats, bools, names): infer's disparity.
    start([NODE, "__name:=tristereo", "_method:=tri-sgm", "_tri_sgm_p1:=30",
           "_census_weight:=0.5", "_fill:=true", "_sgbm_pair:=narrow",
           "_cost_model:=bundled"] + common)
    start([NODE, "__name:=tristereo_pair", "_method:=tri-sgm", "_pair:=true",
           "disparity:=/pair/disparity", "points2:=/pair/points2"] + common)
    start([NODE, "__name:=tristereo_net", "_method:=net", "disparity:=/net/disparity",
           "points2:=/net/points2", "_refine_radius:=12", "_matcher_holes:=background",
           "_matcher_veto_model:=bundled"] + common)
    start([NODE, "__name:=tristereo_raw", "_method:=tri-sgm", "_calib:=" + CALIB,
           "disparity:=/raw/disparity", "points2:=/raw/points2"] + common)
    start([NODE, "__name:=tristereo_compressed", "_method:=tri-sgm", "_transport:=compressed",
           "disparity:=/compressed/disparity", "points2:=/compressed/points2"] + common)
    # JPEG topics under /jpeg and Bayer RGGB ones under /bayer, beside the shared camera_info.
    start([NODE, "__name:=tristereo_jpeg", "_method:=tri-sgm", "_transport:=compressed",
           "disparity:=/jpeg/disparity", "points2:=/jpeg/points2"] +
          [f"{cam}/image_rect/compressed:=/jpeg/{cam}/image_rect/compressed"
           for cam in ("left", "middle", "right")] + common)
    start([NODE, "__name:=tristereo_bayer", "_method:=tri-sgm", "disparity:=/bayer/disparity",
           "points2:=/bayer/points2"] +
          [f"{cam}/image_rect:=/bayer/{cam}/image_rect" for cam in ("left", "middle", "right")] +
          common)
    # Raw, distorted cameras under /dist, rectified by their camera_info (~raw).
    start([NODE, "__name:=tristereo_distorted", "_method:=tri-sgm", "_raw:=true",
           "disparity:=/distorted/disparity", "points2:=/distorted/points2"] +
          [f"{cam}/{topic}:=/dist/{cam}/{topic}" for cam in ("left", "middle", "right")
           for topic in ("image_raw", "camera_info")] + common)

    # The L-shaped rig's cameras under /ls.
    start([NODE, "__name:=tristereo_lshaped", "_method:=tri-sgm", "_layout:=l-shaped",
           "disparity:=/lshaped/disparity", "points2:=/lshaped/points2"] +
          [f"{cam}/{topic}:=/ls/{cam}/{topic}" for cam in ("left", "top", "right")
           for topic in ("image_rect", "camera_info")] + common)

    rospy.init_node("node_check", disable_signals=True)
    received = {"tri": {}, "pair": {}, "net": {}, "raw": {}, "compressed": {}, "distorted": {},
                "jpeg": {}, "bayer": {}, "lshaped": {}, "points": {}, "diagnostics": {}}

    def keep(kind):
        return lambda m: received[kind].__setitem__(round(m.header.stamp.to_sec(), 3), m)

    subs = [rospy.Subscriber("/disparity", DisparityImage, keep("tri")),
            rospy.Subscriber("/pair/disparity", DisparityImage, keep("pair")),
            rospy.Subscriber("/net/disparity", DisparityImage, keep("net")),
            rospy.Subscriber("/raw/disparity", DisparityImage, keep("raw")),
            rospy.Subscriber("/compressed/disparity", DisparityImage, keep("compressed")),
            rospy.Subscriber("/distorted/disparity", DisparityImage, keep("distorted")),
            rospy.Subscriber("/jpeg/disparity", DisparityImage, keep("jpeg")),
            rospy.Subscriber("/bayer/disparity", DisparityImage, keep("bayer")),
            rospy.Subscriber("/lshaped/disparity", DisparityImage, keep("lshaped")),
            rospy.Subscriber("/points2", PointCloud2, keep("points")),
            rospy.Subscriber("/diagnostics", DiagnosticArray,
                             lambda m: [received["diagnostics"].__setitem__(s.name, s)
                                        for s in m.status])]
    pubs = {cam: (rospy.Publisher(f"/{cam}/image_rect", ImageMsg, queue_size=10),
                  rospy.Publisher(f"/{cam}/camera_info", CameraInfo, queue_size=10),
                  rospy.Publisher(f"/{cam}/image_raw", ImageMsg, queue_size=10),
                  rospy.Publisher(f"/{cam}/image_rect/compressed", CompressedImage,
                                  queue_size=10))
            for cam in ("left", "middle", "right")}
    dist_pubs = {cam: (rospy.Publisher(f"/dist/{cam}/image_raw", ImageMsg, queue_size=10),
                       rospy.Publisher(f"/dist/{cam}/camera_info", CameraInfo, queue_size=10))
                 for cam in ("left", "middle", "right")}
    kind_pubs = {cam: (rospy.Publisher(f"/jpeg/{cam}/image_rect/compressed", CompressedImage,
                                       queue_size=10),
                       rospy.Publisher(f"/bayer/{cam}/image_rect", ImageMsg, queue_size=10))
                 for cam in ("left", "middle", "right")}
    l_pubs = {cam: (rospy.Publisher(f"/ls/{cam}/image_rect", ImageMsg, queue_size=10),
                    rospy.Publisher(f"/ls/{cam}/camera_info", CameraInfo, queue_size=10))
              for cam in ("left", "top", "right")}
    # camera_info: six nodes on Left and Right, five on Middle (all but ~calib's, ~raw's and, on
    # Middle, the pair's); image_rect three and two; image_raw and each kind's topics: one.
    wait_for(lambda: all(p.get_num_connections() >= (2 if cam == "middle" else 3)
                         for cam, pair in pubs.items() for p in pair[:2])
             and all(pair[2].get_num_connections() >= 1 for pair in pubs.values())
             and all(pair[3].get_num_connections() >= 1 for pair in pubs.values())
             and all(p.get_num_connections() >= 1 for pair in dist_pubs.values() for p in pair)
             and all(p.get_num_connections() >= 1 for pair in kind_pubs.values() for p in pair)
             and all(p.get_num_connections() >= 1 for pair in l_pubs.values() for p in pair)
             and all(pubs[cam][1].get_num_connections() >= (5 if cam == "middle" else 6)
                     for cam in pubs)
             and all(s.get_num_connections() >= 1 for s in subs),
             60, "the nodes subscribe to the cameras and publish")

    def publish(i, stamps, middle_at=1.0):
        for cam in ("left", "middle", "right"):
            info, image = camera_messages(cam, i, stamps[cam], middle_at)
            pubs[cam][1].publish(info)
            time.sleep(0.05)  # the info first
            pubs[cam][0].publish(image)
            pubs[cam][2].publish(image)
            pubs[cam][3].publish(compressed_message(cam, i, stamps[cam], "png"))
            kind_pubs[cam][0].publish(compressed_message(cam, i, stamps[cam], "jpeg"))
            kind_pubs[cam][1].publish(bayer_message(cam, i, stamps[cam]))
            info, image = distorted_messages(cam, i, stamps[cam])
            dist_pubs[cam][1].publish(info)
            time.sleep(0.05)
            dist_pubs[cam][0].publish(image)
        for cam, stamp in (("left", stamps["left"]), ("top", stamps["middle"]),
                           ("right", stamps["right"])):
            info, image = l_shaped_messages(cam, i, stamp)
            l_pubs[cam][1].publish(info)
            time.sleep(0.05)
            l_pubs[cam][0].publish(image)

    publish(0, {"left": 100.0, "middle": 100.0, "right": 100.0})
    wait_for(lambda: all(100.0 in received[k]
                         for k in ("tri", "pair", "net", "raw", "compressed", "distorted",
                                   "jpeg", "bayer", "lshaped", "points")),
             120,
             "the disparities of the first set")
    # Middle half a second late: not a set (the pair node, which ignores Middle, fuses it).
    publish(1, {"left": 101.0, "middle": 101.5, "right": 101.0})
    publish(1, {"left": 102.0, "middle": 102.0, "right": 102.0})
    wait_for(lambda: 102.0 in received["tri"] and 102.0 in received["points"], 60,
             "the disparity of the third set")
    time.sleep(0.5)
    check(101.0 not in received["tri"] and 101.5 not in received["tri"],
          "views 0.5 s apart (tolerance 0.01 s) are not fused")
    check(101.0 in received["pair"], "the pair node fuses Left and Right of the same stamp")

    # A camera_info that moves Middle changes the rig's ratio: the network node runs the same set
    # at the new ratio with the weights it loaded at its start, not loaded again.
    publish(1, {"left": 103.0, "middle": 103.0, "right": 103.0}, middle_at=0.8)
    wait_for(lambda: 103.0 in received["net"], 60, "the network node's set at another ratio")
    logs.flush()
    with open(os.path.join(WORK, "graph.log")) as f:
        loads = f.read().count("/tristereo_net: the network's weights")
    check(loads == 1 and
          float(np.abs(disparity_of(received["net"][103.0]) -
                       disparity_of(received["net"][102.0])).max()) > 0.01,
          f"a ratio change reaches the network without loading its weights again ({loads} load)")

    diag = received["diagnostics"].get("tristereo_node: /tristereo")
    values = {kv.key: kv.value for kv in diag.values} if diag else {}
    check(values.get("frames_unmatched_left") == "1" and values.get("frames_unmatched_middle") ==
          "1" and values.get("frames_unmatched_right") == "1",
          f"the unfused frames are counted in /diagnostics: {values}")

    # The disparities against the command line's.
    f, b = RIG["focal_px"], RIG["baseline_lr"]
    # The compressed node's PNG views are the raw ones: tri-sgm's disparity.
    for name, reference in (("tri", "tri"), ("pair", "pair"), ("net", "net"), ("raw", "raw"),
                            ("compressed", "tri"), ("distorted", "distorted"), ("jpeg", "jpeg"),
                            ("bayer", "bayer"), ("lshaped", "lshaped")):
        for i, stamp in ((0, 100.0), (1, 102.0)):
            m = received[name].get(stamp)
            if m is None or (reference, i) not in REFERENCE:
                continue
            d = disparity_of(m)
            ref = REFERENCE[(reference, i)]
            ok, diff = same_as_reference(d, ref, m.min_disparity)
            check(m.image.encoding == "32FC1" and ok,
                  f"{name} set {i}: the DisparityImage is `tristereo infer`'s (max difference "
                  f"{diff:.2e} px over {int((ref > 0).sum())} known pixels, unknown below "
                  f"min_disparity)")
            check(abs(m.f - f) < 1e-3 and abs(m.T - b) < 1e-6 and m.max_disparity == MAXDISP,
                  f"{name} set {i}: f {m.f:.2f} T {m.T:.4f} range [{m.min_disparity:g}, "
                  f"{m.max_disparity:g}) are the rig's and the range asked")

    # Sets faster than the network: the node computes the newest and drops the ones between.
    burst = [round(103.0 + 0.1 * k, 3) for k in range(6)]
    for stamp in burst:
        publish(0, {"left": stamp, "middle": stamp, "right": stamp})
    wait_for(lambda: burst[-1] in received["net"], 60, "the network's disparity of the newest set")
    time.sleep(0.3)
    done = [t for t in burst if t in received["net"]]
    diag = received["diagnostics"].get("tristereo_node: /tristereo_net")
    values = {kv.key: kv.value for kv in diag.values} if diag else {}
    dropped = int(values.get("sets_dropped_while_busy", "0"))
    check(burst[-1] in done and len(done) < len(burst) and dropped == len(burst) - len(done),
          f"6 sets 0.15 s apart to the network: {len(done)} computed, the newest among them, "
          f"{dropped} dropped while busy and counted")

    # The point cloud of the third set: its depths are f T / d, and near the rendered truth.
    cloud = received["points"].get(102.0)
    disp = received["tri"].get(102.0)
    if cloud is not None and disp is not None:
        fields = {fl.name: fl.offset for fl in cloud.fields}
        raw = np.frombuffer(bytes(cloud.data), dtype=np.uint8).reshape(cloud.height, cloud.width,
                                                                        cloud.point_step)
        xyz = [raw[:, :, fields[k]:fields[k] + 4].copy().view("<f4")[:, :, 0] for k in "xyz"]
        d = disparity_of(disp)
        truth = read_pfm(os.path.join(SYNTH, "Disparity", "000001.pfm"))
        ok = np.isfinite(xyz[2]) & (d > 0) & (truth > 0)
        z_of_d = f * b / d[ok]
        check(ok.sum() > 0.5 * d.size and np.allclose(xyz[2][ok], z_of_d, rtol=1e-5),
              f"the cloud's depths are f T / d of the disparity ({int(ok.sum())} points)")
        v, u = np.nonzero(ok)
        check(np.allclose(xyz[0][ok], (u - RIG["cx"]) * z_of_d / f, rtol=1e-4, atol=1e-5) and
              np.allclose(xyz[1][ok], (v - RIG["cy"]) * z_of_d / f, rtol=1e-4, atol=1e-5),
              "x and y are the pinhole's rays through each pixel")
        # Small disparities make relative depth errors large, so the truth is compared where the
        # method's error is defined: the disparity each point's depth implies, within 3 px for
        # 85 % of the points (tri-sgm keeps 94 % of these pixels within 3 px).
        error = np.abs(f * b / xyz[2][ok] - truth[ok])
        near = float((error <= 3).mean())
        check(near >= 0.85 and float(error.mean()) <= 2,
              f"{100 * near:.1f} % of the points within 3 px of the rendered disparity (mean "
              f"{float(error.mean()):.2f} px)")
finally:
    stop_all()
    logs.close()

if failures:
    print(f"{len(failures)} check(s) failed; the graph's output is in {WORK}/graph.log")
    with open(os.path.join(WORK, "graph.log")) as f:
        print(f.read()[-4000:])
    sys.exit(1)
print("all checks passed")

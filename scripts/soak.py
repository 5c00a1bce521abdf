#!/usr/bin/env python3
"""Soak and load, as a robot runs the tool: the ROS node fed faster than it keeps up, a
request server (`infer --stdin`) fed bad requests among good ones, and a long --frames stream.

  scripts/soak.py BUILD_DIR OUT_DIR [--node-seconds S] [--requests N] [--frames N]
                  [--node-size WxH] [--size WxH] [--check]

Run with Debian's /usr/bin/python3 (rospy, numpy, PIL). Each part prints its figures and
OUT_DIR/soak.json holds them all:
  node     tristereo_node (tri-sgm, the default method) under its own roscore on 127.0.0.1, three
           image topics with camera_info at --node-size, published at twice the rate the node
           keeps up with (measured first), for --node-seconds; among them, every 25th set a bad
           one (an unknown encoding, views of different sizes, 1x1 views, a set stamped before
           the last, camera_info with a zero focal length). Sets published and dropped, p50 and
           p99 latency (receipt minus the views' stamp), the node's resident memory over time;
           then each malformed kind once to the idle node, which must count it as failed.
  requests `infer --stdin` with --requests requests, a tenth of them bad (a missing file, bytes
           that are not UTF-8, a NUL, malformed JSON, an id served already): every reply present
           and in order, seconds, resident memory over time.
  frames   `infer --frames` over a folder of --frames frames: frames per second, resident memory
           over time.
With --check the exit status is 1 where a part failed its bounds: a process that died, a missing
reply, resident memory whose median over the second half of the run lies more than 32 MB above
the first half's peak (the second half's peak is reported beside it).
"""

import argparse
import json
import os
import shutil
import socket
import subprocess
import sys
import threading
import time

import numpy as np
from PIL import Image

parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
parser.add_argument("build")
parser.add_argument("out")
parser.add_argument("--node-seconds", type=float, default=1800)
parser.add_argument("--requests", type=int, default=10000)
parser.add_argument("--frames", type=int, default=10000)
parser.add_argument("--node-size", default="640x480")
parser.add_argument("--size", default="160x120", help="the requests' and the stream's views")
parser.add_argument("--check", action="store_true")
args = parser.parse_args()
BUILD, OUT = os.path.abspath(args.build), os.path.abspath(args.out)
TOOL = os.path.join(BUILD, "tristereo")
NODE = os.path.join(BUILD, "src", "tristereo_node")
# OUT is emptied only where it is new, empty or an earlier soak's (its marker file in it).
MARKER = ".soak_output"
if os.path.exists(OUT) and os.listdir(OUT) and not os.path.exists(os.path.join(OUT, MARKER)):
    sys.exit(f"soak.py: {OUT} holds files of its own: give a new or empty folder")
shutil.rmtree(OUT, ignore_errors=True)
os.makedirs(OUT)
open(os.path.join(OUT, MARKER), "w").close()
failures = []
results = {}


def say(line):
    print(line, flush=True)


def fail(what):
    failures.append(what)
    say("FAIL " + what)


def size_of(text):
    w, h = (int(v) for v in text.lower().split("x"))
    return w, h


def resident_mb(pid):
    try:
        with open(f"/proc/{pid}/status") as f:
            for line in f:
                if line.startswith("VmRSS:"):
                    return int(line.split()[1]) / 1024.0
    except OSError:
        pass
    return None


class MemoryLog:
    """A process's resident memory every `period` seconds, in a thread of its own."""

    def __init__(self, pid, period=1.0):
        self.samples, self.pid, self.period = [], pid, period
        self.running = True
        self.thread = threading.Thread(target=self.run, daemon=True)
        self.thread.start()

    def run(self):
        t0 = time.time()
        while self.running:
            mb = resident_mb(self.pid)
            if mb is None:
                return
            self.samples.append((time.time() - t0, mb))
            time.sleep(self.period)

    def stop(self):
        self.running = False
        self.thread.join()
        mb = [m for _, m in self.samples]
        if not mb:
            return {}
        half = max(1, len(mb) // 2)
        second = mb[half:] or mb
        # Flat: the second half of the run holds no more than the first, which has the
        # start-up and the first frames' allocations. The check sets the second half's median
        # against the first half's peak: a leak raises the whole second half, whereas a node
        # behind its input peaks for a sample or two (252 MB against a steady 214.5 in a 10-s
        # run that failed on the second half's peak).
        return {"samples": [[round(t, 1), round(m, 1)] for t, m in self.samples],
                "start_mb": round(mb[0], 1), "middle_mb": round(mb[half - 1], 1),
                "end_mb": round(mb[-1], 1), "peak_mb": round(max(mb), 1),
                "second_half_growth_mb": round(max(second) - max(mb[:half]), 1),
                "second_half_median_growth_mb": round(
                    float(np.median(second)) - max(mb[:half]), 1)}


def check_memory(part, memory):
    if args.check and memory.get("second_half_median_growth_mb", 0) > 32:
        fail(f"{part}: resident memory grew by {memory['second_half_median_growth_mb']} MB "
             "(median) in the second half of the run")


def synth(name, size, count):
    w, h = size_of(size)
    folder = os.path.join(OUT, name)
    subprocess.run([TOOL, "synth", "--no-preview", "--out", folder, "--count", str(count),
                    "--width", str(w), "--height", str(h), "--seed", "11"], check=True,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    with open(os.path.join(folder, "rig.json")) as f:
        return folder, json.load(f)


# ---- requests -------------------------------------------------------------------------------

def bad_request(k, views):
    """The k-th bad request line (bytes), its kind."""
    kinds = [(b"missing.png " + views[1] + b" " + views[2], "a missing file"),
             (b"caf\xe9.png " + views[2], "bytes that are not UTF-8"),
             (views[0] + b"\x00.png " + views[2], "a NUL"),
             (b'{"left": "l.png", "right": ', "malformed JSON"),
             (b'{"left": "' + views[0] + b'", "right": "' + views[2] + b'", "id": "twice"}',
              "an id served already")]
    return kinds[k % len(kinds)]


def run_requests():
    folder, _ = synth("request_views", args.size, 4)
    views = [[os.path.join(folder, cam, f"{i:06d}.png").encode() for cam in
              ("Left", "Middle", "Right")] for i in range(4)]
    server = subprocess.Popen([TOOL, "infer", "--stdin", "--out", os.path.join(OUT, "served"),
                               "--no-ply", "--no-depth", "--no-color"],
                              stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                              stderr=open(os.path.join(OUT, "requests.log"), "wb"))
    memory = MemoryLog(server.pid, period=0.25)  # runs of seconds: start-up in the first half
    replies = []
    reader = threading.Thread(target=lambda: replies.extend(
        json.loads(line) for line in server.stdout), daemon=True)
    reader.start()
    t0 = time.time()
    bad = 0
    # The first request with id "twice" is a good one; the bad ones repeat it.
    lines = [b'{"left": "' + views[0][0] + b'", "right": "' + views[0][2] + b'", "id": "twice"}']
    for k in range(1, args.requests):
        if k % 10 == 5:
            line, _ = bad_request(bad, views[k % 4])
            bad += 1
        else:
            line = b" ".join(views[k % 4])
        lines.append(line)
    for line in lines:
        server.stdin.write(line + b"\n")
    server.stdin.close()
    status = server.wait()
    reader.join()
    seconds = time.time() - t0
    memory = memory.stop()
    errors = sum(1 for r in replies if "error" in r)
    in_order = [r.get("line") for r in replies] == list(range(1, args.requests + 1))
    results["requests"] = {"requests": args.requests, "bad": bad, "replies": len(replies),
                           "error_replies": errors, "in_order": in_order,
                           "seconds": round(seconds, 1),
                           "requests_per_second": round(len(replies) / seconds, 1),
                           "exit_status": status, "memory": memory, "size": args.size}
    shown = {k: v for k, v in memory.items() if k != "samples"}
    say(f"requests: {len(replies)} replies to {args.requests} requests ({errors} errors for "
        f"{bad} bad ones), in order: {in_order}, {seconds:.1f} s, memory {shown}")
    if len(replies) != args.requests or not in_order or errors != bad or status not in (0, 1):
        fail(f"requests: {len(replies)} replies, {errors} errors, exit status {status}")
    check_memory("requests", memory)


# ---- frames ---------------------------------------------------------------------------------

def run_frames():
    folder, _ = synth("frame_views", args.size, 4)
    frames = os.path.join(OUT, "frames")
    for cam in ("left", "middle", "right"):
        os.makedirs(os.path.join(frames, cam))
        for k in range(args.frames):  # links: the stream reads each as a file of its own
            os.symlink(os.path.join(folder, cam.capitalize(), f"{k % 4:06d}.png"),
                       os.path.join(frames, cam, f"{k:06d}.png"))
    stats = os.path.join(OUT, "frames.json")
    stream = subprocess.Popen([TOOL, "infer", "--frames", frames, "--out",
                               os.path.join(OUT, "frames_out"), "--json", stats, "--no-ply",
                               "--no-depth", "--no-color"],
                              stdout=subprocess.DEVNULL,
                              stderr=open(os.path.join(OUT, "frames.log"), "wb"))
    memory = MemoryLog(stream.pid, period=0.25)
    status = stream.wait()
    memory = memory.stop()
    figures = json.load(open(stats)) if status == 0 else {}
    results["frames"] = {"frames": args.frames, "exit_status": status, "memory": memory,
                         "size": args.size, **figures}
    shown = {k: v for k, v in memory.items() if k != "samples"}
    say(f"frames: {figures.get('frames')} of {args.frames} frames, "
        f"{figures.get('frames_per_second', 0):.1f} frames/s, exit status {status}, "
        f"memory {shown}")
    if status != 0 or figures.get("frames") != args.frames:
        fail(f"frames: exit status {status}, {figures.get('frames')} frames")
    check_memory("frames", memory)


# ---- node -----------------------------------------------------------------------------------

def free_port():
    s = socket.socket()
    s.bind(("127.0.0.1", 0))
    port = s.getsockname()[1]
    s.close()
    return port


def run_node():
    if not os.path.exists(NODE):
        say("node: skipped, tristereo_node is not built (ROS 1 not installed)")
        results["node"] = {"skipped": True}
        return
    folder, rig = synth("node_views", args.node_size, 4)
    port = free_port()
    os.environ.update(ROS_MASTER_URI=f"http://127.0.0.1:{port}", ROS_IP="127.0.0.1",
                      ROS_HOME=os.path.join(OUT, "ros_home"),
                      ROS_LOG_DIR=os.path.join(OUT, "ros_log"))
    os.environ.pop("ROS_HOSTNAME", None)
    import rosgraph
    import rospy
    from diagnostic_msgs.msg import DiagnosticArray
    from sensor_msgs.msg import CameraInfo, Image as ImageMsg
    from stereo_msgs.msg import DisparityImage

    log = open(os.path.join(OUT, "node.log"), "w")
    core = subprocess.Popen(["roscore", "-p", str(port)], stdout=log, stderr=subprocess.STDOUT)
    node = None
    try:
        master = rosgraph.Master("/soak")
        end = time.time() + 30
        while not master.is_online() and time.time() < end:
            time.sleep(0.1)
        node = subprocess.Popen([NODE, "__name:=tristereo", "_threads:=2"], stdout=log,
                                stderr=subprocess.STDOUT)
        rospy.init_node("soak", disable_signals=True)
        latencies, diagnostics, bad_stamps = [], {}, set()

        def on_disparity(m):
            stamp = m.header.stamp.to_sec()
            if round(stamp, 6) not in bad_stamps:
                latencies.append(time.time() - stamp)

        def on_diagnostics(m):
            for s in m.status:
                if s.name == "tristereo_node: /tristereo":
                    diagnostics.update({kv.key: kv.value for kv in s.values})

        subs = [rospy.Subscriber("/disparity", DisparityImage, on_disparity, queue_size=50),
                rospy.Subscriber("/diagnostics", DiagnosticArray, on_diagnostics)]
        cams = ("left", "middle", "right")
        pubs = {cam: (rospy.Publisher(f"/{cam}/image_rect", ImageMsg, queue_size=4),
                      rospy.Publisher(f"/{cam}/camera_info", CameraInfo, queue_size=4))
                for cam in cams}
        offset = {"left": 0.0, "middle": rig["baseline_lm"], "right": rig["baseline_lr"]}
        pixels = {(cam, i): np.asarray(Image.open(os.path.join(folder, cam.capitalize(),
                                                               f"{i:06d}.png")).convert("RGB"))
                  for cam in cams for i in range(4)}
        end = time.time() + 60
        while time.time() < end and not (
                all(p.get_num_connections() >= 1 for pair in pubs.values() for p in pair) and
                all(s.get_num_connections() >= 1 for s in subs)):
            time.sleep(0.1)

        def message(cam, image, stamp, encoding="rgb8", focal=None):
            info = CameraInfo()
            info.header.stamp = stamp
            info.height, info.width = image.shape[:2]
            f = rig["focal_px"] if focal is None else focal
            info.P = [f, 0, rig["cx"], -f * offset[cam], 0, f, rig["cy"], 0, 0, 0, 1, 0]
            m = ImageMsg()
            m.header.stamp = stamp
            m.height, m.width = image.shape[:2]
            m.encoding, m.step = encoding, image.shape[1] * 3
            m.data = image.tobytes()
            return info, m

        def publish(k, bad=None):
            stamp = rospy.Time.from_sec(time.time() - (10 if bad == "stamped before" else 0))
            for cam in cams:
                image = pixels[(cam, k % 4)]
                if bad == "1x1 views":
                    image = image[:1, :1].copy()
                if bad == "views of different sizes" and cam == "middle":
                    image = image[: image.shape[0] // 2].copy()
                encoding = "yuv411" if bad == "an unknown encoding" and cam == "left" else "rgb8"
                focal = 0.0 if bad == "a zero focal length" else None
                info, m = message(cam, image, stamp, encoding, focal)
                pubs[cam][1].publish(info)
                pubs[cam][0].publish(m)
            if bad:
                bad_stamps.add(round(stamp.to_sec(), 6))

        # The rate the node keeps up with: 20 sets, one at a time.
        t0 = time.time()
        for k in range(20):
            before = len(latencies)
            publish(k)
            wait_end = time.time() + 60
            while len(latencies) == before and time.time() < wait_end:
                time.sleep(0.005)
        keep_up = 20 / (time.time() - t0)
        rate = 2 * keep_up
        say(f"node: keeps up with {keep_up:.2f} sets/s alone; publishing at {rate:.2f} sets/s "
            f"for {args.node_seconds:.0f} s")
        latencies.clear()
        memory = MemoryLog(node.pid, period=5.0 if args.node_seconds >= 120 else 1.0)
        kinds = ["an unknown encoding", "views of different sizes", "1x1 views", "stamped before",
                 "a zero focal length"]
        published = bad = 0
        t0 = time.time()
        while time.time() - t0 < args.node_seconds and node.poll() is None:
            kind = kinds[(published // 25) % len(kinds)] if published % 25 == 24 else None
            publish(published, kind)
            bad += kind is not None
            published += 1
            time.sleep(max(0.0, t0 + published / rate - time.time()))
        time.sleep(3)
        memory = memory.stop()
        # A bad set the node dropped while busy (it keeps the newest set only) was never read:
        # under load, whether one is counted is chance. Each malformed kind sent to the idle
        # node is counted as failed, and the node lives on.
        uncounted = []
        for kind in kinds:
            if kind == "stamped before":  # a late set, not a malformed one: it may be matched
                continue
            before = int(diagnostics.get("sets_failed", 0))
            publish(published, kind)
            published += 1
            wait_end = time.time() + 10
            while int(diagnostics.get("sets_failed", 0)) == before and time.time() < wait_end:
                time.sleep(0.01)
            if int(diagnostics.get("sets_failed", 0)) == before:
                uncounted.append(kind)
        alive = node.poll() is None
        p = np.percentile(latencies, [50, 99]) if latencies else [float("nan")] * 2
        results["node"] = {
            "seconds": round(time.time() - t0, 1), "size": args.node_size,
            "keeps_up_sets_per_second": round(keep_up, 2),
            "published_sets_per_second": round(rate, 2), "sets_sent": published, "bad_sets": bad,
            "disparities_received": len(latencies),
            "received_per_second": round(len(latencies) / args.node_seconds, 2),
            "latency_p50_s": round(float(p[0]), 3), "latency_p99_s": round(float(p[1]), 3),
            "diagnostics": diagnostics, "bad_sets_sent_idle_uncounted": uncounted,
            "alive": alive, "memory": memory}
        say(f"node: {len(latencies)} disparities for {published} sets sent ({bad} bad), "
            f"latency p50 {p[0]:.3f} s p99 {p[1]:.3f} s, alive: {alive}, memory "
            f"{ {k: v for k, v in memory.items() if k != 'samples'} }, "
            f"diagnostics {diagnostics}")
        if not alive or not latencies:
            fail(f"node: alive {alive}, {len(latencies)} disparities")
        if uncounted:
            fail(f"node: a bad set sent to the idle node was not counted as failed: {uncounted}")
        check_memory("node", memory)
    finally:
        for p in (node, core):
            if p is not None and p.poll() is None:
                p.terminate()
                try:
                    p.wait(timeout=15)
                except subprocess.TimeoutExpired:
                    p.kill()


run_requests()
run_frames()
run_node()
with open(os.path.join(OUT, "soak.json"), "w") as f:
    json.dump(results, f, indent=2)
say(f"{len(failures)} failure(s); figures in {os.path.join(OUT, 'soak.json')}")
sys.exit(1 if failures and args.check else 0)

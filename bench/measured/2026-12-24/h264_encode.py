"""Encode a folder of grey PNG frames (frame1.png ... frameN.png) as one H.264 video (PyAV).

    python h264_encode.py FOLDER OUT.mp4 FPS CRF

Run with a Python that has PyAV (`av`), OpenCV and NumPy (not a shearzone dependency): libx264,
yuv420p, two B-frames, the encoder's default group of pictures (250), at the film's rate.
"""

import re
import sys
from fractions import Fraction
from pathlib import Path

import av
import cv2
import numpy as np

folder, dst, fps, crf = Path(sys.argv[1]), sys.argv[2], float(sys.argv[3]), sys.argv[4]
files = sorted(folder.glob("frame*.png"), key=lambda p: int(re.findall(r"\d+", p.name)[-1]))
first = cv2.imread(str(files[0]), cv2.IMREAD_GRAYSCALE)
h, w = first.shape
out = av.open(dst, "w")
rate = Fraction(fps).limit_denominator(1000)
s = out.add_stream("libx264", rate=rate)
s.width, s.height = w // 2 * 2, h // 2 * 2
s.pix_fmt = "yuv420p"
s.options = {"crf": crf, "bf": "2"}
for f in files:
    g = cv2.imread(str(f), cv2.IMREAD_GRAYSCALE)[: s.height, : s.width]
    rgb = np.repeat(g[:, :, None], 3, axis=2)
    frame = av.VideoFrame.from_ndarray(rgb, format="rgb24").reformat(format="yuv420p")
    for p in s.encode(frame):
        out.mux(p)
for p in s.encode():
    out.mux(p)
out.close()

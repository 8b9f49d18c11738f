"""Match two meshes from Python, evaluate and draw the result.

    pip install ./crates/fm-py            # from the repository root
    python crates/fm-py/examples/match_pair.py \
        fixtures/pair/creature_a.off fixtures/pair/creature_b.off \
        --landmarks fixtures/pair/landmarks.txt --gt-map fixtures/pair/gt_a_to_b.txt -o out/

Without --landmarks the match starts landmark-free (geodesic extremity
hypotheses scored without ground truth; weak on non-isometric pairs). The output folder gets the files of `fm match -o`
(src_to_tgt.txt, tgt_to_src.txt, fmap_12.txt, fmap_21.txt, summary.json)
and pair.png, the picture of `fm render`.
"""

import argparse
import time
from pathlib import Path

import numpy as np

import fmkit


def main():
    parser = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    parser.add_argument("src", help="source mesh S1 (.off, .obj, .ply)")
    parser.add_argument("tgt", help="target mesh S2")
    parser.add_argument("--landmarks", help="file of 'source_id target_id' lines, 0-based")
    parser.add_argument("--preset", default=fmkit.DEFAULT_PRESET, choices=fmkit.PRESETS)
    parser.add_argument("--gt-map", help="ground-truth map file: a target id per source vertex")
    parser.add_argument("-o", "--out", type=Path, help="output folder")
    args = parser.parse_args()

    src, tgt = fmkit.load_mesh(args.src), fmkit.load_mesh(args.tgt)
    print(f"source {src!r}\ntarget {tgt!r}")
    landmarks = None
    if args.landmarks:
        # (L, 2): source vertex, target vertex.
        landmarks = np.loadtxt(args.landmarks, dtype=np.int64, comments="#", ndmin=2)

    t = time.perf_counter()
    result = fmkit.match(src, tgt, preset=args.preset, landmarks=landmarks)
    print(f"{result!r} in {time.perf_counter() - t:.2f} s")
    # src_to_tgt[i]: the target vertex of source vertex i (original ids).
    print(f"src_to_tgt[:5] = {result.src_to_tgt[:5]}, C_12 is {result.fmap_12.shape}")
    for warning in result.warnings:
        print("warning:", warning)

    if args.gt_map:
        gt = np.loadtxt(args.gt_map, dtype=np.int64, comments="#")
        metrics = fmkit.evaluate(src, tgt, result.src_to_tgt, result.tgt_to_src, gt_map=gt)
        print("accuracy {accuracy:.3f}  bijectivity {bijectivity:.3f}  coverage {coverage:.1f}%".format(**metrics))

    if args.out:
        written = result.write(args.out)
        fmkit.render(src, tgt, result.src_to_tgt, args.out / "pair.png", result.tgt_to_src,
                     views="front,back", size=(1200, 1200))
        print("wrote", ", ".join(written + [str(args.out / "pair.png")]))


if __name__ == "__main__":
    main()

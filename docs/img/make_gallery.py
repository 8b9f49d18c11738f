"""Make the pictures of docs/gallery.md from the shared meshes.

    cargo build --release -p fm-cli
    python3 docs/img/make_gallery.py [--fm target/release/fm] [--data ../shared/data]

Every map comes from `fm match` with its default options (preset, Laplacian,
K, initialization); the only input added is a landmark file where the text
says so: for FAUST_r and TOSCA, 5 pairs of ground-truth template points
chosen by farthest-point sampling on the source (what `cargo xtask eval
--init landmarks` does), for lion -> cat the pairs shipped with the data.
"Before" is the initialization itself: `fm match --preset zoomout` with
`nit = 0` and `k_init = 5`, one conversion of the 5 x 5 landmark map.
Each picture is `fm render --size 800x800` with two views (PNG, under
200 KB). Accuracies (`fm eval`, x100) are printed for the captions.
Python 3 standard library only; the work files go to a temporary folder.
"""
import argparse
import math
import os
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
REPO = os.path.dirname(os.path.dirname(HERE))


def run(fm, *args):
    out = subprocess.run([fm, "-q", *args], capture_output=True, text=True)
    if out.returncode != 0:
        sys.exit("fm %s failed:\n%s" % (" ".join(args), out.stderr))
    return out.stdout


def read_off_vertices(path):
    with open(path) as f:
        words = [w for line in f if not line.startswith("#") for w in line.split()]
    assert words[0] == "OFF"
    n = int(words[1])
    return [tuple(float(x) for x in words[4 + 3 * i: 7 + 3 * i]) for i in range(n)]


def read_ids(path):
    with open(path) as f:
        return [int(line) for line in f if line.strip()]


def template_landmarks(src_off, src_vts, tgt_vts, path, count=5):
    """`count` ground-truth pairs far apart on the source (farthest-point
    sampling in 3D over the template points), written as 0-based "i j"."""
    verts = read_off_vertices(src_off)
    a, b = read_ids(src_vts), read_ids(tgt_vts)
    points = [verts[i - 1] for i in a]
    chosen = [0]
    dist = [math.dist(p, points[0]) for p in points]
    while len(chosen) < count:
        k = max(range(len(points)), key=dist.__getitem__)
        chosen.append(k)
        dist = [min(d, math.dist(p, points[k])) for d, p in zip(dist, points)]
    with open(path, "w") as f:
        f.write("".join("%d %d\n" % (a[k] - 1, b[k] - 1) for k in chosen))


def accuracy(fm, src, tgt, out, gt):
    text = run(fm, "eval", src, tgt, "--map", os.path.join(out, "src_to_tgt.txt"), *gt, "--json")
    return float(text.split('"accuracy":')[1].split(",")[0])


def picture(fm, src, tgt, out, name, views):
    png = os.path.join(HERE, name)
    run(fm, "render", src, tgt, "--map", os.path.join(out, "src_to_tgt.txt"),
        "--map-back", os.path.join(out, "tgt_to_src.txt"),
        "--views", views, "--size", "800x800", "-o", png)
    size = os.path.getsize(png)
    assert size <= 200_000, "%s is %d bytes" % (name, size)
    return png


def main():
    parser = argparse.ArgumentParser()
    parser.add_argument("--fm", default=os.path.join(REPO, "target/release/fm"))
    parser.add_argument("--data", default=os.path.join(REPO, "../shared/data"))
    args = parser.parse_args()
    fm, data = args.fm, args.data
    work = tempfile.mkdtemp(prefix="fm_gallery_")
    init_only = os.path.join(work, "init_only.toml")
    with open(init_only, "w") as f:
        f.write('preset = "zoomout"\nnit = 0\nk_init = 5\n')

    results = []

    def series(src, tgt, gt, views, runs):
        """`fm match` per (key, extra options, picture), scored and drawn."""
        for key, extra, name in runs:
            out = os.path.join(work, key)
            run(fm, "match", src, tgt, "-o", out, *extra)
            results.append((name, accuracy(fm, src, tgt, out, gt)))
            picture(fm, src, tgt, out, name, views)

    def template_pair(folder, a, b):
        src, tgt = (os.path.join(data, folder, n + ".off") for n in (a, b))
        vts = [os.path.join(data, folder, "corres", n + ".vts") for n in (a, b)]
        lmk = os.path.join(work, folder + "_landmarks.txt")
        template_landmarks(src, vts[0], vts[1], lmk)
        return src, tgt, ["--gt-vts", *vts], lmk

    # FAUST_r: a flipped map (default, no landmarks) next to a right one.
    src, tgt, gt, lmk = template_pair("faust_r", "tr_reg_041", "tr_reg_051")
    series(src, tgt, gt, "front,back", [
        ("faust_default", [], "faust_r_flipped.png"),
        ("faust_landmarks", ["--landmarks", lmk], "faust_r_right.png"),
        ("faust_init", ["--landmarks", lmk, "--config", init_only], "faust_r_before.png"),
    ])

    # TOSCA: gorilla -> man, before and after, from 5 template landmarks.
    # TOSCA stands along +z: cameras on -y and +y, +z up.
    src, tgt, gt, lmk = template_pair("tosca_noniso_r", "8_gorilla_01", "8_man_01")
    series(src, tgt, gt, "0:-90,180:90", [
        ("tosca_init", ["--landmarks", lmk, "--config", init_only], "tosca_before.png"),
        ("tosca", ["--landmarks", lmk], "tosca_after.png"),
    ])

    # Lion -> cat with the shipped landmarks ("cat_id lion_id": swapped).
    lc = os.path.join(data, "lion_cat")
    src, tgt = os.path.join(lc, "lion-00.off"), os.path.join(lc, "cat-00.off")
    lmk = os.path.join(work, "lion_cat_landmarks.txt")
    with open(os.path.join(lc, "landmarks.txt")) as f, open(lmk, "w") as out:
        for line in f:
            if line.strip() and not line.startswith("#"):
                cat, lion = line.split()
                out.write("%s %s\n" % (lion, cat))
    series(src, tgt, ["--gt-map", os.path.join(lc, "lion2cat")], "right,front", [
        ("lion_init", ["--landmarks", lmk, "--config", init_only], "lion_cat_before.png"),
        ("lion", ["--landmarks", lmk], "lion_cat_after.png"),
    ])

    for name, acc in results:
        print("%-22s accuracy %.2f" % (name, acc))


if __name__ == "__main__":
    main()

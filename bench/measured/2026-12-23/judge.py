import json, sys
def load(fs):
    d = {}
    for f in fs:
        for l in open(f):
            r = json.loads(l); d[r["seed"]] = r
    return d
b = load(["decide_branch_A.jsonl", "decide_branch_B.jsonl"]); m = load(["decide_main_A.jsonl", "decide_main_B.jsonl"])
seeds = sorted(set(b) & set(m))
dark = [s for s in seeds if b[s]["wall"] == "dark"]; other = [s for s in seeds if b[s]["wall"] != "dark"]
ref = lambda r: "error" in r
print(f"films {len(seeds)}: dark {len(dark)}, other {len(other)}")
print(f"A dark refused: main {sum(ref(m[s]) for s in dark)}, branch {sum(ref(b[s]) for s in dark)}")
acc = [s for s in dark if not ref(b[s])]
zs = [abs(b[s]['z_r']) for s in acc]
print(f"B accepted dark {len(acc)}: beyond 3 sd {sum(z > 3 for z in zs)}, beyond 2 sd {sum(z > 2 for z in zs)}; max |z| {max(zs):.2f}")
new = [s for s in acc if ref(m[s])]
zc = [b[s]['zc'] for s in new]
print(f"B newly accepted {len(new)}: centre beyond 3 sd {sum(z > 3 for z in zc)}; max {max(zc) if zc else 0:.2f}; dr range {min(b[s]['dr'] for s in new):+.3f}..{max(b[s]['dr'] for s in new):+.3f}")
same = [s for s in other if (b[s].get("cal") == m[s].get("cal") if not ref(m[s]) else b[s].get("error") == m[s].get("error"))]
print(f"C other walls identical {len(same)} of {len(other)}; differ: {[s for s in other if s not in same]}")
both = [s for s in dark if not ref(m[s])]
bad = [s for s in both if ref(b[s]) or abs(b[s]['z_r']) > max(abs(m[s]['z_r']), 2)]
print(f"D dark main accepted {len(both)}: worse {bad}; ", [(s, round(m[s]['z_r'],2), None if ref(b[s]) else round(b[s]['z_r'],2)) for s in both])
print("refused by branch:", [(s, b[s]['grain_px'], b[s]['error'][18:120]) for s in dark if ref(b[s])])
print("new:", new)
for s in seeds:
    if ref(m[s]) and b[s]['wall']!='dark': print('other refused', s, b[s]['wall'], m[s]['error'][18:100])

#!/usr/bin/env python3
"""Writes three 32x32 maps in the Moving AI format (docs: README, "hexa world --import") with 48
start/goal problems each, for docs/reactive.md's study of larger worlds: `random` (each cell
blocked with probability 0.2), `maze` (a perfect maze of corridors two cells wide between walls
one cell thick) and `rooms` (4 x 4 rooms of 6 or 7 cells a side, each wall between two
rooms with a door two cells wide at a random place, or none, one time in four). A problem's optimal length is the octile one (a diagonal step may not cut a blocked
cell's corner). Deterministic: the same files each time.

    python3 examples/maps/generate.py examples/maps
"""
import heapq
import math
import os
import random
import sys

def octile(grid, s, g):
    H=len(grid); W=len(grid[0])
    dist={s:0}; pq=[(0,s)]
    while pq:
        d,(x,y)=heapq.heappop(pq)
        if (x,y)==g: return d
        if d>dist[(x,y)]: continue
        for dx in (-1,0,1):
            for dy in (-1,0,1):
                if dx==dy==0: continue
                nx,ny=x+dx,y+dy
                if not(0<=nx<W and 0<=ny<H) or grid[ny][nx]!='.': continue
                if dx and dy and (grid[y][nx]!='.' or grid[ny][x]!='.'): continue
                nd=d+(math.sqrt(2) if dx and dy else 1)
                if nd<dist.get((nx,ny),1e18): dist[(nx,ny)]=nd; heapq.heappush(pq,(nd,(nx,ny)))
    return None
def write(name, grid, rng, n=48, mind=8):
    H=len(grid); W=len(grid[0])
    open(name+'.map','w').write(f"type octile\nheight {H}\nwidth {W}\nmap\n"+"\n".join(''.join(r) for r in grid)+"\n")
    free=[(x,y) for y in range(H) for x in range(W) if grid[y][x]=='.']
    lines=["version 1"]
    while len(lines)<n+1:
        s=rng.choice(free); g=rng.choice(free)
        d=octile(grid,s,g)
        if d is None or d<mind: continue
        lines.append(f"0\t{name}.map\t{W}\t{H}\t{s[0]}\t{s[1]}\t{g[0]}\t{g[1]}\t{d:.8f}")
    open(name+'.map.scen','w').write("\n".join(lines)+"\n")
def random_map(seed):
    rng=random.Random(seed)
    g=[['.' if rng.random()>0.2 else '@' for _ in range(32)] for _ in range(32)]
    return g, rng
def maze_map(seed):
    # 32x32, corridors 2 cells wide, walls 1 cell: cells of 3 (2 free + 1 wall), 10x10 maze + border
    rng=random.Random(seed)
    N=10; g=[['@']*32 for _ in range(32)]
    def carve(cx,cy):
        for y in range(1+3*cy,3+3*cy):
            for x in range(1+3*cx,3+3*cx): g[y][x]='.'
    seen={(0,0)}; st=[(0,0)]; carve(0,0)
    while st:
        cx,cy=st[-1]
        nb=[(cx+dx,cy+dy,dx,dy) for dx,dy in ((1,0),(-1,0),(0,1),(0,-1)) if 0<=cx+dx<N and 0<=cy+dy<N and (cx+dx,cy+dy) not in seen]
        if not nb: st.pop(); continue
        nx,ny,dx,dy=rng.choice(nb); carve(nx,ny)
        # open the wall between
        if dx==1:
            for y in range(1+3*cy,3+3*cy): g[y][3+3*cx]='.'
        if dx==-1:
            for y in range(1+3*cy,3+3*cy): g[y][3*cx]='.'
        if dy==1:
            for x in range(1+3*cx,3+3*cx): g[3+3*cy][x]='.'
        if dy==-1:
            for x in range(1+3*cx,3+3*cx): g[3*cy][x]='.'
        seen.add((nx,ny)); st.append((nx,ny))
    return g, rng
def rooms_map(seed):
    rng=random.Random(seed)
    g=[['.']*32 for _ in range(32)]
    for i in range(32): g[0][i]=g[31][i]=g[i][0]=g[i][31]='@'
    for k in (8,16,24):
        for i in range(32): g[k][i]='@'; g[i][k]='@'
    # doors 2 cells wide in each wall segment between junctions
    for k in (8,16,24):
        for a,b in ((0,8),(8,16),(16,24),(24,32)):
            if rng.random()<0.75:
                d=rng.randint(a+1,b-3); g[k][d]=g[k][d+1]='.'
            if rng.random()<0.75:
                d=rng.randint(a+1,b-3); g[d][k]=g[d+1][k]='.'
    return g, rng

if __name__ == "__main__":
    out = sys.argv[1] if len(sys.argv) > 1 else os.path.dirname(os.path.abspath(__file__))
    os.chdir(out)
    for kind, make in (("random", random_map), ("maze", maze_map), ("rooms", rooms_map)):
        grid, rng = make(100)
        write(kind, grid, rng)

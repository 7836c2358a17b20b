#!/usr/bin/env python3
"""Module-level import cycles of a Rust crate, for CI: `python3 tools/import_cycles.py DIR...`
(each DIR a crate's `src`). A module depends on another when it names a path into it
(`crate::a::b`, `super::x`, `use super::{...}`), through `pub use` re-exports to the module that
defines the item; a child naming its ancestors does not count (a parent's items are its
children's context), nor do `#[cfg(test)] mod tests`. Prints every cycle and exits 1 if any.
A textual check, not a compiler: it reads paths, not macros or glob imports."""

import os
import re
import sys


def cycles(root):
    mods={}
    for d,_,fs in os.walk(root):
        for f in fs:
            if not f.endswith('.rs'): continue
            p=os.path.join(d,f); rel=os.path.relpath(p,root)[:-3]
            parts=rel.split('/')
            if parts[-1] in('mod','lib'): parts=parts[:-1]
            mods['::'.join(parts)]=p
    names=set(mods)
    def resolve(cur, path):
        segs=path.split('::')
        base=cur.split('::') if cur else []
        if segs[0]=='crate': base=[]; segs=segs[1:]
        elif segs[0]=='super':
            while segs and segs[0]=='super': base=base[:-1]; segs=segs[1:]
        elif segs[0]=='self': segs=segs[1:]
        else: return None
        # longest module prefix
        best=None
        for i in range(len(segs),-1,-1):
            m='::'.join(base+segs[:i])
            if m in names: best=m; break
        return best
    reexp={}
    for m,p in mods.items():
        src=open(p).read()
        for mm in re.finditer(r'pub(?:\([^)]*\))? use ((?:crate|self|super|[a-z_][a-z0-9_]*)(?:::[a-z_][a-z0-9_]*)*)::(?:\{([^}]*)\}|([A-Za-z_][A-Za-z0-9_]*))',src):
            base=mm.group(1)
            if not base.startswith(('crate','super','self')): base='self::'+base
            items=[i.strip().split(' ')[0] for i in (mm.group(2) or mm.group(3)).split(',') if i.strip()]
            for it in items:
                t=resolve(m,base)
                if t: reexp[(m,it)]=t
    edges={}
    for m,p in mods.items():
        s=open(p).read()
        # drop test modules
        s=re.split(r'#\[cfg\(test\)\]\s*mod tests',s)[0]
        s=re.sub(r'//[^\n]*','',s)
        deps=set()
        for mm in re.finditer(r'\b((?:crate|super|self)(?:::(?:super|[A-Za-z_][A-Za-z0-9_]*))*)(::\{([^}]*)\})?',s):
            path=mm.group(1)
            if mm.group(3):
                for item in mm.group(3).split(','):
                    item=item.strip().split(' ')[0]
                    if item:
                        t=resolve(m,path+'::'+item.split('::')[0] if item!='self' else path)
                        name=item.split('::')[0]
                        if t and (t,name) in reexp: t=reexp[(t,name)]
                        if t: deps.add(t)
            t=resolve(m,path)
            last=path.split('::')[-1]
            if t and (t,last) in reexp: t=reexp[(t,last)]
            if t: deps.add(t)
        deps.discard(m)
        # ignore deps on ancestors (parent re-exports) and root
        edges[m]={d for d in deps if not (m.startswith(d+'::') or d=='')}
    # find cycles (SCC)
    idx={};low={};st=[];on=set();res=[];c=[0]
    def sc(v):
        idx[v]=low[v]=c[0];c[0]+=1;st.append(v);on.add(v)
        for w in edges.get(v,()):
            if w not in idx: sc(w);low[v]=min(low[v],low[w])
            elif w in on: low[v]=min(low[v],idx[w])
        if low[v]==idx[v]:
            comp=[]
            while True:
                w=st.pop();on.discard(w);comp.append(w)
                if w==v:break
            if len(comp)>1: res.append(comp)
    sys.setrecursionlimit(10000)
    for v in list(edges):
        if v not in idx: sc(v)
    return [(sorted(comp), {a: sorted(edges[a] & set(comp)) for a in comp}) for comp in res]

def main():
    found = False
    for root in sys.argv[1:]:
        for comp, edges in cycles(root):
            found = True
            print(f"{root}: import cycle between {', '.join(comp)}")
            for module, targets in edges.items():
                print(f"    {module} -> {', '.join(targets)}")
    if not found:
        print(f"no import cycles in {', '.join(sys.argv[1:])}")
    sys.exit(1 if found else 0)


if __name__ == "__main__":
    main()

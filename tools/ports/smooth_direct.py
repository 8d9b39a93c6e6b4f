"""smooth_direct.py -- the direct light of tests/crosscheck/smooth.scene's
octahedron, integrated without either renderer.

    python3 tools/ports/smooth_direct.py

For two pixel regions of the 128 x 96 image (the crosscheck's
octahedron_upper_left and _right), the mean radiance a camera ray sees from
the lamp alone (albedo 0.7 / pi x Le x the lamp's solid-angle integral of
cos at the receiver x cos at the lamp), flat and with the radial vn
interpolated (mcpm's rule: nothing where the view or the light direction
lies on different sides of the shading and the geometric normal), on 3 x 3
rays a pixel and a 16 x 16 grid over the lamp.  It is what `mcpm --pt-paths
'EL|EDL'` and Cycles with `--max-bounces 0` should both give
(docs/verification.md, "Smooth meshes in the importer").
"""
import math
def sub(a, b): return [a[i]-b[i] for i in range(3)]
def dot(a,b): return sum(a[i]*b[i] for i in range(3))
def cross(a,b): return [a[1]*b[2]-a[2]*b[1],a[2]*b[0]-a[0]*b[2],a[0]*b[1]-a[1]*b[0]]
def nrm(a): l=math.sqrt(dot(a,a)); return [x/l for x in a]
V=[(1,0,0),(-1,0,0),(0,1,0),(0,-1,0),(0,0,1),(0,0,-1)]
F=[(0,2,4),(2,1,4),(1,3,4),(3,0,4),(2,0,5),(1,2,5),(3,1,5),(0,3,5)]
P=[(x,y+1,z) for x,y,z in V]
eye=[0,2.2,5]; look=[0,0.8,0]; W,H=128,96
fwd=nrm(sub(look,eye)); right=nrm(cross(fwd,[0,1,0])); up=cross(right,fwd)
t=math.tan(math.radians(20)); asp=W/H
def hit(o,d):
    best=None
    for f in F:
        a,b,c=[P[i] for i in f]
        e1,e2=sub(b,a),sub(c,a); pv=cross(d,e2); det=dot(e1,pv)
        if abs(det)<1e-12: continue
        tv=sub(o,a); u=dot(tv,pv)/det; qv=cross(tv,e1); v=dot(d,qv)/det; tt=dot(e2,qv)/det
        if u<0 or v<0 or u+v>1 or tt<=0: continue
        if best is None or tt<best[0]: best=(tt,f,u,v)
    return best
def L(px,py,mode):
    d=nrm([fwd[i]+(2*px/W-1)*t*asp*right[i]+(1-2*py/H)*t*up[i] for i in range(3)])
    h=hit(eye,d)
    if not h: return None
    tt,f,u,v=h
    p=[eye[i]+tt*d[i] for i in range(3)]
    ng=nrm(cross(sub(P[f[1]],P[f[0]]),sub(P[f[2]],P[f[0]])))
    ns=nrm([(1-u-v)*V[f[0]][i]+u*V[f[1]][i]+v*V[f[2]][i] for i in range(3)]) if mode else ng
    wo=[-x for x in d]
    if mode==1 and dot(wo,ns)<=0: return 0.0
    n=16; s=0
    for i in range(n):
        for j in range(n):
            q=[-0.5+(i+0.5)/n,3.5,-0.5+(j+0.5)/n]
            w=sub(q,p); r2=dot(w,w); w=[x/math.sqrt(r2) for x in w]
            cl=w[1]  # lamp normal (0,-1,0): cos = -(-w.y)
            if cl<=0 or dot(w,ng)<=0: continue
            cs=dot(w,ns)
            if cs<=0: continue
            s+=cs*cl/r2/(n*n)
    return 20*0.7/math.pi*s
for mode,name in ((0,'flat'),(1,'smooth')):
    for rect in ((51,24,61,40),(67,24,77,40)):
        vals=[]
        for py in range(rect[1],rect[3]):
            for px in range(rect[0],rect[2]):
                acc=[L(px+(a+0.5)/3,py+(b+0.5)/3,mode) for a in range(3) for b in range(3)]
                acc=[x if x is not None else 0 for x in acc]
                vals.append(sum(acc)/len(acc))
        print(name, rect, sum(vals)/len(vals))

# SPDX-License-Identifier: MIT
# compare file A (cols 2-6) with ref B (cols 10-14); print percentiles
{ for(k=2;k<=6;k++){ d=$k-$(k+8); if(d<0)d=-d; n++; v[n]=d; if (d<1e-3) a++; if (d<1e-2) b++; } }
END { asort(v); printf "n=%d median=%.1e p90=%.1e p95=%.1e max=%.1e  <1e-3: %.0f%%  <1e-2: %.0f%%\n", n, v[int(n/2)], v[int(0.9*n)], v[int(0.95*n)], v[n], 100*a/n, 100*b/n }

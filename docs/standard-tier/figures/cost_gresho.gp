# cost_gresho.png: written by hydrobench report; to redraw it, run gnuplot cost_gresho.gp in this folder
set terminal pngcairo size 800,600 noenhanced font ',10'
set output 'cost_gresho.png'
set title 'gresho: l1_vphi against CPU seconds through the ladder'
set logscale xy
set xlabel 'CPU seconds (one thread)'
set ylabel 'L1 error of azimuthal velocity v_phi'
set key outside right top
set format y '%.0e'
set yrange [0.00106:0.235]
set arrow from graph 0, first 0.01 to graph 1, first 0.01 nohead dt 2 lc rgb 'gray'
plot 'cost_gresho_cartesian.dat' u 3:2 w lp lw 2 lc 1 pt 5 t 'cartesian', '' u 3:2:(sprintf('%d', $1)) w labels offset 0.8,0.6 font ',8' notitle, 'cost_gresho_cartesian_order-1.dat' u 3:2 w lp lw 2 lc 2 pt 6 t 'cartesian[order=1]', '' u 3:2:(sprintf('%d', $1)) w labels offset 0.8,0.6 font ',8' notitle, 'cost_gresho_voronoi.dat' u 3:2 w lp lw 2 lc 3 pt 7 t 'voronoi', '' u 3:2:(sprintf('%d', $1)) w labels offset 0.8,0.6 font ',8' notitle, 'cost_gresho_sph.dat' u 3:2 w lp lw 2 lc 4 pt 8 t 'sph', '' u 3:2:(sprintf('%d', $1)) w labels offset 0.8,0.6 font ',8' notitle, 'cost_gresho_sph_formulation-tsph.dat' u 3:2 w lp lw 2 lc 5 pt 9 t 'sph[formulation=tsph]', '' u 3:2:(sprintf('%d', $1)) w labels offset 0.8,0.6 font ',8' notitle, 'cost_gresho_mfm.dat' u 3:2 w lp lw 2 lc 6 pt 10 t 'mfm', '' u 3:2:(sprintf('%d', $1)) w labels offset 0.8,0.6 font ',8' notitle, 'cost_gresho_mfv.dat' u 3:2 w lp lw 2 lc 7 pt 5 t 'mfv', '' u 3:2:(sprintf('%d', $1)) w labels offset 0.8,0.6 font ',8' notitle, 'cost_gresho_sph_neighbours-32.0.dat' u 3:2 w lp lw 2 lc 8 pt 6 t 'sph[neighbours=32.0]', '' u 3:2:(sprintf('%d', $1)) w labels offset 0.8,0.6 font ',8' notitle, 'cost_gresho_sph_kernel-quintic.dat' u 3:2 w lp lw 2 lc 1 pt 7 t 'sph[kernel=quintic]', '' u 3:2:(sprintf('%d', $1)) w labels offset 0.8,0.6 font ',8' notitle
unset output

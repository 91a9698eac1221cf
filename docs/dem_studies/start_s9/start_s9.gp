set terminal pngcairo size 1400,900 font ',11'
set output 'start_s9.png'
set multiplot layout 2,2 title 'Start of constant-p shearing: p / p_{target} (row means of 1000 steps, p_{target} = 50 kPa), old vs new start'
set xlabel 'axial strain {/Symbol e}_1 (%)'
set ylabel 'p / p_{target}'
set yrange [0:1.3]
set xrange [0:0.5]
set grid
set key bottom right
set title '500 disks'
plot 'start_s9_old_500.dat' using ($1*100):2 with linespoints pt 7 ps 0.6 lw 2 dt 2 lc rgb '#d62728' title 'old start', 'start_s9_new_500.dat' using ($1*100):2 with linespoints pt 7 ps 0.6 lw 2 dt 1 lc rgb '#1f77b4' title 'new start', 0.9 with lines dt 3 lc rgb '#888888' notitle, 1.1 with lines dt 3 lc rgb '#888888' notitle
set title '1500 disks'
plot 'start_s9_old_1500.dat' using ($1*100):2 with linespoints pt 7 ps 0.6 lw 2 dt 2 lc rgb '#d62728' title 'old start', 'start_s9_new_1500.dat' using ($1*100):2 with linespoints pt 7 ps 0.6 lw 2 dt 1 lc rgb '#1f77b4' title 'new start', 0.9 with lines dt 3 lc rgb '#888888' notitle, 1.1 with lines dt 3 lc rgb '#888888' notitle
set title '5651 disks'
plot 'start_s9_old_5651.dat' using ($1*100):2 with linespoints pt 7 ps 0.6 lw 2 dt 2 lc rgb '#d62728' title 'old start', 'start_s9_new_5651.dat' using ($1*100):2 with linespoints pt 7 ps 0.6 lw 2 dt 1 lc rgb '#1f77b4' title 'new start', 0.9 with lines dt 3 lc rgb '#888888' notitle, 1.1 with lines dt 3 lc rgb '#888888' notitle
set title '20000 disks'
plot 'start_s9_old_20000.dat' using ($1*100):2 with linespoints pt 7 ps 0.6 lw 2 dt 2 lc rgb '#d62728' title 'old start', 'start_s9_new_20000.dat' using ($1*100):2 with linespoints pt 7 ps 0.6 lw 2 dt 1 lc rgb '#1f77b4' title 'new start', 0.9 with lines dt 3 lc rgb '#888888' notitle, 1.1 with lines dt 3 lc rgb '#888888' notitle
unset multiplot

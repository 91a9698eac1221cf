# gnuplot docs/dem_studies/contraction_s36/contraction_s36.gp  (from the repository root; reads contraction_s36_summary.csv)
# The largest contraction at the start of constant-p shearing (50 kPa, eps_1 + eps_3) against the void ratio at
# the start of shearing: the whole box (left) and the interior, 3 mean diameters from every wall (right).
set terminal pngcairo size 1200,500 font ',11'
set output 'docs/dem_studies/contraction_s36/contraction_s36.png'
set datafile separator ','
f = 'docs/dem_studies/contraction_s36/contraction_s36_summary.csv'
prep(s) = strstrt(s, 'prep') > 0
set multiplot layout 1,2
set grid
set ylabel 'largest contraction, eps_1 + eps_3 [%]'
set key left top Left reverse box opaque
set yrange [0:1.1]
set xlabel 'void ratio of the box at the start of shearing'
set title 'whole box'
plot f every ::2 using ($2 == 5651 ? $5 : 1/0):8 with points pt 7 ps 1.5 title '5651 disks, preset', \
     '' every ::2 using ($2 == 1500 && !prep(strcol(1)) ? $5 : 1/0):8 with points pt 5 ps 1.5 title '1500, preset', \
     '' every ::2 using ($2 == 1500 && prep(strcol(1)) ? $5 : 1/0):8 with points pt 9 ps 1.7 title '1500, preparation friction 25 / 20 deg', \
     '' every ::2 using ($2 == 500 ? $5 : 1/0):8 with points pt 13 ps 1.7 title '500, preset'
set xlabel 'void ratio of the interior at the start of shearing'
set title 'interior (3 mean diameters from every wall)'
plot f every ::2 using ($2 == 5651 ? $6 : 1/0):9 with points pt 7 ps 1.5 title '5651 disks, preset', \
     '' every ::2 using ($2 == 1500 && !prep(strcol(1)) ? $6 : 1/0):9 with points pt 5 ps 1.5 title '1500, preset', \
     '' every ::2 using ($2 == 1500 && prep(strcol(1)) ? $6 : 1/0):9 with points pt 9 ps 1.7 title '1500, preparation friction 25 / 20 deg', \
     '' every ::2 using ($2 == 500 ? $6 : 1/0):9 with points pt 13 ps 1.7 title '500, preset'
unset multiplot

set terminal pngcairo size 1100,450 font 'Sans,10' noenhanced
set output "compare_toy.png"
set datafile separator ','
set style fill solid 0.6 border -1
set boxwidth 0.6
set grid ytics
set multiplot layout 1,2 title "toy: CMDP (delta = 0.1) vs greedy baselines, 500 physical trials each"
set title 'Success probability'
set key bottom right
set yrange [0:1.05]
set xtics rotate by -30
plot "compare_toy.csv" every ::1 using 0:3:xtic(1) with boxes lc rgb '#4477aa' notitle, \
  '' every ::1 using 0:3:4:5 with yerrorbars lc rgb 'black' pt 0 notitle, \
  0.9 with lines dt 2 lc rgb 'red' title 'required 1 - delta'
set title 'Expected duration over successful trials [s]'
set yrange [0:*]
plot "compare_toy.csv" every ::1 using 0:6:xtic(1) with boxes lc rgb '#228833' notitle, \
  '' every ::1 using 0:6:7 with yerrorbars lc rgb 'black' pt 0 title '+- 1 sd', \
  523.225 with lines dt 2 lc rgb 'black' title 'best-range tour, no battery limit'
unset multiplot

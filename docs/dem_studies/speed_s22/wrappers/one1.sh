#!/bin/bash
a=("$@"); a[${#a[@]}-1]=1
exec taskset -c 1 /tmp/s22/bench_ahead "${a[@]}"

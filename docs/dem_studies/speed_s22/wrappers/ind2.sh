#!/bin/bash
a=("$@"); a[${#a[@]}-1]=1
exec /tmp/s22/bench_ahead "${a[@]}" --independent 2

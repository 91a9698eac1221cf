// Session 21: round trip of a flag between two threads pinned to CPU 0 and CPU 1 (the cost
// of one cross-core hop of the team protocol, docs/dem_speed.md "Session 21").
// Build and run: g++ -O2 -pthread -o /tmp/pingpong pingpong.cpp && /tmp/pingpong 200000
// round trip of a flag between two pinned threads
#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>
#include <pthread.h>
#include <immintrin.h>
#include <vector>
#include <algorithm>
alignas(64) std::atomic<unsigned> ping{0};
alignas(64) std::atomic<unsigned> pong{0};
static void pin(int c){cpu_set_t s;CPU_ZERO(&s);CPU_SET(c,&s);pthread_setaffinity_np(pthread_self(),sizeof s,&s);}
int main(int argc,char**argv){
  int N=argc>1?atoi(argv[1]):200000;
  std::thread t([&]{pin(1);for(unsigned i=1;i<=(unsigned)N;++i){while(ping.load(std::memory_order_acquire)!=i)_mm_pause();pong.store(i,std::memory_order_release);}});
  pin(0);
  for(int rep=0;rep<10;++rep){
    auto t0=std::chrono::steady_clock::now();
    unsigned base=rep*(N/10);
    for(unsigned i=base+1;i<=base+N/10;++i){ping.store(i,std::memory_order_release);while(pong.load(std::memory_order_acquire)!=i)_mm_pause();}
    double s=std::chrono::duration<double>(std::chrono::steady_clock::now()-t0).count();
    printf("round trip %.1f ns\n",s/(N/10)*1e9);
  }
  t.join();
}

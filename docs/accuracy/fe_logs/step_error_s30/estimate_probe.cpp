// Session 30 diagnostic (not built by the project): for recorded UMAT calls (fe_demo Debug/UMAT call log)
// of one attempt and iteration that asked PNEWDT < 1, the step error estimate E of the same call with the
// strain increment scaled by 4, 1, 1/4, 1/16, 1/64, 1/256 (E found by bisection on PROPS(21) = tol: the
// smallest tol that is not flagged). Build: g++ -O2 -std=c++20 estimate_probe.cpp -o probe -ldl
// Run: ./probe libmicroplast_umat.so calls.csv ATTEMPT ITERATION MAX_CALLS [ETA_FADE]
// E(scale) for recorded UMAT calls: bisection on PROPS(21) = tol for the flag
#include <dlfcn.h>
#include <array>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>
#include <map>
using UmatFunction = void (*)(double *, double *, double *, double *, double *, double *, double *, double *,
                              double *, double *, const double *, const double *, const double *,
                              const double *, const double *, const double *, const double *, const double *,
                              const char *, const int *, const int *, const int *, const int *,
                              const double *, const int *, const double *, const double *, double *,
                              const double *, const double *, const double *, const int *, const int *,
                              const int *, const int *, const int *, int *, std::size_t);
UmatFunction umat;
struct Call { std::array<double,4> stress, stran, dstran; std::vector<double> statev; };
double pnewdt_of(const Call& c, std::vector<double> props, double tol, const std::array<double,4>& d, std::array<double,4>* out=nullptr) {
  props[20] = tol;
  std::array<double,4> s = c.stress; std::vector<double> sv = c.statev; double dd[16];
  double sse=0,spd=0,scd=0,rpl=0,ddsddt[4]={},drplde[4]={},drpldt=0,temp=0,dtemp=0,predef=0,dpred=0,celent=0.1,dtime=1;
  const double time[2]={1,1}; const double id[9]={1,0,0,0,1,0,0,0,1}, coords[3]={0,0,0};
  int ndi=3,nshr=1,ntens=4,nstatv=(int)sv.size(),nprops=(int)props.size(),layer=1,kspt=1,kstep=2,kinc=1,noel=1,npt=1;
  double pn = 1e30; std::string cm="microstructural";
  umat(s.data(), sv.data(), dd, &sse,&spd,&scd,&rpl,ddsddt,drplde,&drpldt,c.stran.data(), d.data(), time,&dtime,&temp,&dtemp,&predef,&dpred,cm.c_str(),&ndi,&nshr,&ntens,&nstatv,props.data(),&nprops,coords,id,&pn,&celent,id,id,&noel,&npt,&layer,&kspt,&kstep,&kinc,cm.size());
  if (out) *out = s;
  return pn;
}
double estimate(const Call& c, const std::vector<double>& props, const std::array<double,4>& d) {
  double lo = 1e-12, hi = 1.0;
  if (pnewdt_of(c, props, hi, d) < 1) return INFINITY;
  if (pnewdt_of(c, props, lo, d) >= 1) return 0;
  for (int k = 0; k < 50; ++k) { double m = std::sqrt(lo*hi); (pnewdt_of(c, props, m, d) < 1 ? lo : hi) = m; }
  return hi;
}
int main(int argc, char** argv) {
  void* h = dlopen(argv[1], RTLD_NOW); umat = (UmatFunction)dlsym(h, "umat_");
  std::ifstream in(argv[2]); int want_attempt = std::atoi(argv[3]); int want_it = std::atoi(argv[4]); int maxn = std::atoi(argv[5]);
  double eta = argc > 6 ? std::atof(argv[6]) : -1;
  std::string line; std::vector<double> props; std::vector<std::string> cols;
  int n = 0;
  while (std::getline(in, line)) {
    if (line.rfind("# props:", 0) == 0) { std::stringstream ss(line.substr(8)); std::string it; while (std::getline(ss, it, ',')) props.push_back(std::stod(it)); continue; }
    if (line[0] == '#') continue;
    if (cols.empty()) { std::stringstream ss(line); std::string it; while (std::getline(ss, it, ',')) cols.push_back(it); continue; }
    std::stringstream ss(line); std::string it; std::vector<double> v; while (std::getline(ss, it, ',')) v.push_back(std::stod(it));
    std::map<std::string,double> r; for (size_t i = 0; i < cols.size(); ++i) r[cols[i]] = v[i];
    if ((int)r["attempt"] != want_attempt || (int)r["iteration"] != want_it) continue;
    if (r["pnewdt"] >= 1) continue;
    Call c; for (int k=0;k<4;++k){c.stress[k]=r["stress_in_"+std::to_string(k+1)]; c.stran[k]=r["stran_"+std::to_string(k+1)]; c.dstran[k]=r["dstran_"+std::to_string(k+1)];}
    for (int k=1;k<=8;++k) c.statev.push_back(r["statev_in_"+std::to_string(k)]);
    std::vector<double> pr = props; if (eta > 0) pr[13] = eta;
    const double p = -(c.stress[0]+c.stress[1]+c.stress[2])/3;
    std::printf("el %d pt %d p %.6g q_in? dstran %.3e %.3e %.3e %.3e dev %.3e:", (int)r["noel"], (int)r["npt"], p, c.dstran[0], c.dstran[1], c.dstran[2], c.dstran[3], c.dstran[0]+c.dstran[1]);
    for (double s : {4.0, 1.0, 0.25, 1.0/16, 1.0/64, 1.0/256}) {
      std::array<double,4> d; for (int k=0;k<4;++k) d[k]=s*c.dstran[k];
      std::printf(" %.3g", estimate(c, pr, d));
    }
    std::printf("\n");
    if (++n >= maxn) break;
  }
}

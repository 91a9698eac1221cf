#pragma once
// Snapshot files of a DEM state: contacts (CsvTable, documented in docs/dem.md),
// particles, VTU for ParaView, and the force-chain picture (paper Fig. 5).
#include <filesystem>
#include <map>
#include <string>

#include "microplast/dem/simulation.hpp"

namespace microplast::dem {

/// <base>.contacts.csv (id_i,id_j,alpha_deg,branch_length,f_n,f_t,sliding; one row per
/// particle-particle contact, `comments` as "# key: value") and <base>.particles.csv
/// (id,x,y,r,vx,vy,omega).
void write_contact_snapshot(const std::filesystem::path& base, const Simulation& sim,
                            const std::map<std::string, std::string>& comments);

/// <base>.particles.vtu (points with radius, velocity, omega, id) and
/// <base>.contacts.vtu (lines between centres / to wall contact points, cell data f_n, f_t).
void write_vtu(const std::filesystem::path& base, const Simulation& sim);

/// <base>.forcechain.csv: segments (centre to centre, or to the wall contact point)
/// with a line width proportional to f_n; the title goes in a comment.
void write_force_chain_csv(const std::filesystem::path& base, const Simulation& sim, const std::string& title);
/// <base>.forcechain.png from <base>.forcechain.csv (paper Fig. 5). False if no picture.
bool render_force_chain(const std::filesystem::path& base, const Box& box);
/// The box of a snapshot: the "# box: xlo xhi ylo yhi" comment of its <base>.contacts.csv
/// (written with 17 digits, so the snapshot's box to the last bit). Four finite numbers with
/// xhi > xlo and yhi > ylo, else an InputError naming the file and the comment's line (field
/// 'box (line N)'); a file without the comment: InputError naming the file and the field 'box'.
/// The peak force chain is drawn with it (the peak snapshot is written before the end of the
/// stage, its box is not the box at the end), and so is every picture of --redraw.
Box snapshot_box(const std::filesystem::path& contacts_csv);

}  // namespace microplast::dem

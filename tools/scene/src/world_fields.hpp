#pragma once
// Each scene object kind's fields, declared once (name, member, allowed range): world.json's
// writer and reader (world_json.cpp) and validate() (world.cpp) walk the same list. The reader
// walks it in this order, so that the first bad field is the one named.
//
// A visitor F has text(key, string&), vec3(key, Vec3&) (finite), number(key, double&, Range),
// optionalNumber(key, double&, fallback, Range) (absent from JSON: the fallback), look(uint64&) and
// roof(RoofStyle&).
#include "gapf/scene/world.hpp"

namespace gapf::scene::fields {

enum class Range { Any, Finite, NonNegative, Positive };

// Every object: its id and where it stands first, its look (appearance seed) last, and between
// them its own sizes (sizes()).
template <class F, class T, class Sizes>
void object(F& f, T& o, const char* position_key, Vec3& p_W, Sizes&& sizes) {
  f.text("id", o.id);
  f.vec3(position_key, p_W);
  sizes();
  f.look(o.look);
}

template <class F>
void of(F& f, Tree& t) {
  object(f, t, "base", t.base_W, [&] {
    f.number("trunk_radius", t.trunk_radius, Range::Positive);
    f.number("trunk_height", t.trunk_height, Range::NonNegative);
    f.number("canopy_radius", t.canopy_radius, Range::Positive);
  });
}
template <class F>
void of(F& f, Pole& o) {
  object(f, o, "base", o.base_W, [&] {
    f.number("radius", o.radius, Range::Positive);
    f.number("height", o.height, Range::Positive);
  });
}
template <class F>
void of(F& f, Sign& s) {
  object(f, s, "base", s.base_W, [&] {
    f.number("pole_radius", s.pole_radius, Range::Positive);
    f.number("height", s.height, Range::Positive);
    f.number("plate_w", s.plate_w, Range::Positive);
    f.number("plate_h", s.plate_h, Range::Positive);
    f.optionalNumber("heading_deg", s.heading_deg, 0.0, Range::Finite);
  });
}
template <class F>
void of(F& f, Building& b) {
  object(f, b, "centre", b.centre_W, [&] {
    f.number("size_x", b.size_x, Range::Positive);
    f.number("size_y", b.size_y, Range::Positive);
    f.number("height", b.height, Range::Positive);
    f.roof(b.roof);
    f.optionalNumber("roof_height", b.roof_height, 0.0, Range::Any);  // checked against the roof style
  });
}
template <class F>
void of(F& f, Car& c) {
  object(f, c, "centre", c.centre_W, [&] {
    f.number("length", c.length, Range::Positive);
    f.number("width", c.width, Range::Positive);
    f.number("height", c.height, Range::Positive);
    f.optionalNumber("heading_deg", c.heading_deg, 0.0, Range::Any);
  });
}

// The object lists of a world with their JSON names, in file order.
template <class World, class Fn>
void eachList(World& w, Fn&& fn) {
  fn(w.trees, "trees");
  fn(w.poles, "poles");
  fn(w.signs, "signs");
  fn(w.buildings, "buildings");
  fn(w.cars, "cars");
}

}  // namespace gapf::scene::fields

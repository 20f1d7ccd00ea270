# An S-curve for the virtual test of running safety under longitudinal compressive force (railmodel lcf,
# docs/method.md section 12): two reverse arcs of R 150 m with a short straight between them, no transitions
# and no cant, as in yard and crossover connections. The layout of EN 15839 / UIC 530-2 (radius, intermediate
# straight) could not be read in a public source (docs/freight_data.md, D2); R 150 m is the smallest radius
# that vehicles with side buffers must negotiate in Germany (EBO; docs/freight_data.md, S25), and 6 m the
# shortest straight that German rules allow between reverse curves below R 200 m on new track (EBOA
# section 6 (2); docs/freight_data.md, E).
name: S-curve R 150 m - 6 m - R 150 m, no cant
gauge: 1.435                   # m, standard gauge
rail_profile: "60E1"           # EN 13674-1 (quoted: YAML 1.2 tools read 60E1 as 600)
rail_inclination: 0.025        # 1:40
alignment:
  - type: tangent
    length: 150.0              # m, room for the test consist (5 vehicles, 146 m) before the S-curve
  - type: arc
    length: 30.0               # m, longer than a vehicle's bogie-pivot distance (19 m)
    radius: 150.0              # m
    direction: left
  - type: tangent
    length: 6.0                # m, intermediate straight
  - type: arc
    length: 30.0               # m
    radius: 150.0              # m
    direction: right
  - type: tangent
    length: 150.0              # m, room for the consist after the S-curve
support:                       # co-running track section under each wheelset: both 60E1 rails on B90 concrete
                               # sleepers at 0.6 m (the plain-line track of tracks/curve_r260.yaml; no values for
                               # yard track were found) in ballast; per rail, one mass-spring-damper fitted to the
                               # point receptance of the rail on its pad-sleeper-ballast foundation
                               # (railmodel.track.support.co_running_section; component data and sources in
                               # docs/track_data.md); values for both rails
  lateral_mass: 660.0          # kg, 2 x 330: lateral receptance peak at 48 Hz
  vertical_mass: 1162.0        # kg, 2 x 581: vertical receptance peak at 63 Hz
  roll_inertia: 654.0          # kg m^2, the vertical masses at +-0.75 m (2 x 581 x 0.75^2)
  lateral_stiffness: 6.0e7     # N/m, 2 x 30.0 (rail I_lat 513 cm^4, fastening 30 MN/m, ballast 25 MN/m per seat)
  vertical_stiffness: 1.832e8  # N/m, 2 x 91.6 (pad 200 MN/m, ballast 40 MN/m per seat; Zhai et al. 2004's components: 2 x 81)
  roll_stiffness: 1.031e8      # N m/rad, the vertical stiffnesses at +-0.75 m (2 x 91.6e6 x 0.75^2)
  lateral_damping: 1.41e5      # N s/m, 2 x 70.5: height of the lateral receptance peak
  vertical_damping: 2.89e5     # N s/m, 2 x 144.5: height of the vertical peak (damping ratio 0.31)
  roll_damping: 1.626e5        # N m s/rad, the vertical dampers at +-0.75 m
two_layer_support:             # the same track in two layers (simulation.track_model: co_running_two_layer): per
                               # rail, the rail on its pads over the sleepers in the ballast, a two-mass chain fitted
                               # to the same point receptance over 2-1000 Hz, static stiffness kept
                               # (railmodel.track.support.two_layer_section; docs/track_data.md); values for both
                               # rails, roll from the vertical values at +-0.75 m
  rail:                        # the rails; springs and dampers: pads and fastenings, to the sleeper layer
    lateral_mass: 37.2         # kg, 2 x 18.6
    vertical_mass: 81.1        # kg, 2 x 40.5
    roll_inertia: 45.6         # kg m^2, 2 x 40.5 x 0.75^2
    lateral_stiffness: 9.654e7 # N/m, 2 x 48.3
    vertical_stiffness: 7.120e8  # N/m, 2 x 356.0
    roll_stiffness: 4.005e8    # N m/rad, 2 x 356.0e6 x 0.75^2
    lateral_damping: 1.889e5   # N s/m, 2 x 94.5
    vertical_damping: 1.695e5  # N s/m, 2 x 84.7
    roll_damping: 9.533e4      # N m s/rad, 2 x 84.7e3 x 0.75^2
  sleeper:                     # sleepers and ballast; springs and dampers: the ballast, to ground
    lateral_mass: 1105.6       # kg, 2 x 552.8
    vertical_mass: 923.0       # kg, 2 x 461.5
    roll_inertia: 519.2        # kg m^2, 2 x 461.5 x 0.75^2
    lateral_stiffness: 1.584e8 # N/m, 2 x 79.2
    vertical_stiffness: 2.467e8  # N/m, 2 x 123.3
    roll_stiffness: 1.388e8    # N m/rad, 2 x 123.3e6 x 0.75^2
    lateral_damping: 2.154e5   # N s/m, 2 x 107.7
    vertical_damping: 3.192e5  # N s/m, 2 x 159.6
    roll_damping: 1.796e5      # N m s/rad, 2 x 159.6e3 x 0.75^2

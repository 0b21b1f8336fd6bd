# The extreme fillet (tooth root) principal stresses of one gear over one publish window.
# The fillet surface is traction-free, so its principal stress is the tangential stress there.

# Possible values of the *_flank fields: which side of the tooth the fillet is on, by geometry
# (as the model's fe::tables::Flank). A planet tooth is loaded on one flank by the sun mesh and
# on the other by the ring mesh, so "drive" and "coast" would not name a side.

# The flank at positive angles from the tooth's axis (in the direction of positive rotation).
uint8 FLANK_POSITIVE=0
# The flank at negative angles from the tooth's axis (the mirror image).
uint8 FLANK_NEGATIVE=1
# No tooth was loaded in the window, so there is no extreme (the stress is 0).
uint8 FLANK_NONE=255

# Largest tensile principal stress in any fillet of the gear [Pa], >= 0.
float64 max_tensile_stress

# Tooth that carries max_tensile_stress, in [0, Z) (numbering as in ManufacturingErrors).
uint32 max_tensile_tooth

# Flank of the fillet that carries max_tensile_stress: one of FLANK_*.
uint8 max_tensile_flank

# Model time of the step at which max_tensile_stress occurs after the window start (the
# header's stamp); 0 with FLANK_NONE.
builtin_interfaces/Duration max_tensile_time_offset

# Largest compressive principal stress in any fillet of the gear [Pa], <= 0 (the most negative).
float64 max_compressive_stress

# Tooth that carries max_compressive_stress, in [0, Z).
uint32 max_compressive_tooth

# Flank of the fillet that carries max_compressive_stress: one of FLANK_*.
uint8 max_compressive_flank

# Model time of the step at which max_compressive_stress occurs after the window start (the
# header's stamp); 0 with FLANK_NONE.
builtin_interfaces/Duration max_compressive_time_offset

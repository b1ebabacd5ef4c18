"""Special values of a family: where, exactly, a one-parameter family changes.

`family_curve` writes the configuration curves of every member of a planar or spherical
four-bar family as one polynomial in the joints' half-angles and the family coordinate;
`candidates` computes, exactly, the finitely many values where that curve can change
(Singular eliminations); `special_values` analyses each of them and one member of each
interval between them with the exact core, and says what the list proves.
"""

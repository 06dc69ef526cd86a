MeshVersionFormatted 2
Dimension 2
SolAtVertices
2000000000
1 3
100 0 100
100 0 100
100 0 100
End
